#!/usr/bin/env bash
# Writes the DDS Security files of one scenario's participants (openssl):
#   launch_scripts/make_security.sh SCENARIO DIR [--bin DIR]   (every domain id 0..232 is allowed)
# DIR/ca.pem (the run's certificate authority; its key DIR/private/ca_key.pem), a signed
# governance document DIR/governance.p7s, and per participant (grid_sim, utility, every
# house_<id>, observer) DIR/<name>/cert.pem, key.pem and a signed permissions.p7s:
#   house_<id>  publishes FlexibilityRange.house_<id>, MeterReading.house_<id> and
#               StepDone.house_<id>; subscribes to SimClock (partition "houses"),
#               MeterStatus.house_<id> and DispatchSignal.house_<id>; nothing else;
#   utility     subscribes to every house's range, GridState and SimClock ("utility");
#               publishes ControlPlan, every DispatchSignal.house_<id>, DispatchLog (the
#               recorder's copy of the dispatches) and StepDone;
#   grid_sim    runs the feeder and records: publishes SimClock, GridState, GridEvents and
#               every MeterStatus.house_<id>; subscribes to StepDone, ControlPlan and every
#               house's range, reading and StepDone, and DispatchLog (the recorder's files);
#   observer    subscribes to GridState, GridEvents, SimClock, ControlPlan and StepDone
#               (the hubs'), never a house topic; publishes nothing.
# (the XML schema wants a grant's publish rules before its subscribe rules.)
# Governance: unauthenticated participants refused, discovery, liveliness and RTPS
# messages protected, every topic's data encrypted. Reuses the CA and the identities
# already in DIR, makes the missing ones; keys are written mode 0600 in 0700 folders.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
usage() { sed -n '2,21p' "$0"; }
die() { echo "make_security.sh: $*" >&2; exit 2; }
[[ $# -ge 1 ]] || { usage; exit 2; }
case "$1" in
  -h|--help) usage; exit 0 ;;
  -*) echo "make_security.sh: unknown option '$1' (SCENARIO and DIR come first)" >&2; usage >&2; exit 2 ;;
esac
[[ $# -ge 2 ]] || { usage >&2; exit 2; }
scenario="$1"; dir="$2"; shift 2
bin="$root/build/bin"
while [[ $# -gt 0 ]]; do
  case "$1" in
    --bin) [[ $# -ge 2 ]] || die "--bin needs a folder"; bin="$2"; shift 2 ;;
    -h|--help) usage; exit 0 ;;
    *) echo "make_security.sh: unknown option '$1'" >&2; usage >&2; exit 2 ;;
  esac
done
[[ -f "$scenario" ]] || die "scenario file '$scenario' not found"
command -v openssl > /dev/null || die "openssl not found (apt-get install openssl; launch_scripts/setup.sh does)"
[[ -x "$bin/grid_sim" ]] || die "$bin/grid_sim missing; run launch_scripts/setup.sh"
houses=$("$bin/grid_sim" houses --scenario "$scenario") || die "cannot read the houses of '$scenario'"

umask 077
mkdir -p "$dir/private"
chmod 700 "$dir" "$dir/private"
dir="$(cd "$dir" && pwd)"
org="GEI Blackstart"
# RFC 2253: most specific first, as Fast DDS compares it with the certificate's subject.
subject_of() { echo "CN=$1,O=$org,C=US"; }
not_before=$(date -u -d '-1 day' +%Y-%m-%dT%H:%M:%S)
not_after=$(date -u -d '+3650 days' +%Y-%m-%dT%H:%M:%S)

if [[ ! -f "$dir/ca.pem" || ! -f "$dir/private/ca_key.pem" ]]; then
  openssl req -x509 -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes -days 3650 \
    -keyout "$dir/private/ca_key.pem" -out "$dir/ca.pem" -subj "/C=US/O=$org/CN=GEI run CA" 2> /dev/null ||
    die "openssl could not make the CA"
fi
sign() {  # in.xml out.p7s
  openssl smime -sign -in "$1" -text -out "$2" -signer "$dir/ca.pem" -inkey "$dir/private/ca_key.pem" ||
    die "openssl could not sign $1"
}
identity() {  # name
  local n="$1" d="$dir/$1"
  mkdir -p "$d"
  if [[ ! -f "$d/cert.pem" || ! -f "$d/key.pem" ]]; then
    openssl req -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes -keyout "$d/key.pem" -out "$d/req.csr" \
      -subj "/C=US/O=$org/CN=$n" 2> /dev/null || die "openssl could not make $n's key"
    openssl x509 -req -in "$d/req.csr" -CA "$dir/ca.pem" -CAkey "$dir/private/ca_key.pem" -CAcreateserial \
      -CAserial "$dir/private/ca.srl" -days 3650 -out "$d/cert.pem" 2> /dev/null || die "openssl could not sign $n's certificate"
    rm -f "$d/req.csr"
  fi
}
topics() { local t; for t in "$@"; do echo "            <topic>$t</topic>"; done; }
rule() {  # publish|subscribe partition(or -) topics...
  local kind="$1" part="$2"; shift 2
  [[ $# -gt 0 ]] || return 0
  echo "        <$kind>"
  echo "          <topics>"
  topics "$@"
  echo "          </topics>"
  [[ "$part" != - ]] && echo "          <partitions><partition>$part</partition></partitions>"
  echo "        </$kind>"
}
permissions() {  # name, then the allow rules' XML on stdin
  local n="$1"
  {
    echo '<?xml version="1.0" encoding="UTF-8"?>'
    echo '<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">'
    echo '  <permissions>'
    echo "    <grant name=\"$n\">"
    echo "      <subject_name>$(subject_of "$n")</subject_name>"
    echo "      <validity><not_before>$not_before</not_before><not_after>$not_after</not_after></validity>"
    echo '      <allow_rule>'
    echo '        <domains><id_range><min>0</min><max>232</max></id_range></domains>'
    cat
    echo '      </allow_rule>'
    echo '      <default>DENY</default>'
    echo '    </grant>'
    echo '  </permissions>'
    echo '</dds>'
  } > "$dir/$n/permissions.xml"
  sign "$dir/$n/permissions.xml" "$dir/$n/permissions.p7s"
}

cat > "$dir/governance.xml" <<'EOF'
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains><id_range><min>0</min><max>232</max></id_range></domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>ENCRYPT</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>NONE</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
EOF
sign "$dir/governance.xml" "$dir/governance.p7s"

all_house() { local t="$1" h; for h in $houses; do echo "$t.house_$h"; done; }
identity grid_sim
{ rule publish houses SimClock
  rule publish utility SimClock
  rule publish - GridState GridEvents $(all_house MeterStatus)
  rule subscribe - StepDone ControlPlan $(all_house StepDone) $(all_house MeterReading) $(all_house FlexibilityRange) DispatchLog
} | permissions grid_sim
identity utility
{ rule publish - ControlPlan DispatchLog StepDone $(all_house DispatchSignal)
  rule subscribe utility SimClock
  rule subscribe - GridState $(all_house FlexibilityRange)
} | permissions utility
identity observer
{ rule subscribe utility SimClock
  rule subscribe - GridState GridEvents ControlPlan StepDone
} | permissions observer
for h in $houses; do
  identity "house_$h"
  { rule publish - "FlexibilityRange.house_$h" "MeterReading.house_$h" "StepDone.house_$h"
    rule subscribe houses SimClock
    rule subscribe - "MeterStatus.house_$h" "DispatchSignal.house_$h"
  } | permissions "house_$h"
done
echo "make_security: CA, governance and $(( $(wc -w <<< "$houses") + 3 )) identities with their permissions in $dir"
