#!/usr/bin/python3
"""Every program's command line: each executable of build/bin and each script of
launch_scripts/ answers --help (exit 0, its usage on stdout) and rejects --no-such-option
(exit 2, a message on stderr naming it), both at once, without starting any work.

Usage: cli.py BIN_DIR. Programs are found by listing the two folders, so a new one is
checked without an edit here; one that cannot follow the convention is in EXCLUDED.
"Without starting any work": each call has a short timeout, runs in an empty folder that
must stay empty, and writes nothing on stdout when it refuses an option.
"""
import os
import pathlib
import signal
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parents[2]
SCRIPTS = ROOT / "launch_scripts"
TIMEOUT_S = 20  # a --help is instant; importing matplotlib on a busy machine is not
UNKNOWN = "--no-such-option"

# Checks a program is exempt from, with why. The checks: "help" (--help), "unknown"
# (UNKNOWN exits 2, quickly, stdout empty) and "named" (the message names UNKNOWN).
EXCLUDED = {
    # An option it does not know is passed on to run_scenario.sh, which refuses it, but
    # only after set-up (a build) and the results folder: not a call to make in a test.
    "demo.sh": {"unknown": "unknown options go on to run_scenario.sh after set-up"},
}


def programs(bin_dir):
    """(name, path) of every executable of bin_dir and every script of launch_scripts/."""
    found = []
    for folder in (bin_dir, SCRIPTS):
        for p in sorted(folder.iterdir()):
            if p.is_file() and os.access(p, os.X_OK):
                found.append((p.name, p))
    return found


def unrunnable_scripts():
    """Files of launch_scripts/ that are not executable: the documented `launch_scripts/x`
    would not run them, and this test would not see them."""
    return [p.name for p in sorted(SCRIPTS.iterdir()) if p.is_file() and not os.access(p, os.X_OK)]


def call(path, arg):
    """(exit code or None on timeout, stdout, stderr, files left in the working folder)."""
    with tempfile.TemporaryDirectory(prefix="gei_cli_") as cwd:
        proc = subprocess.Popen([str(path), arg], cwd=cwd, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, text=True, start_new_session=True)
        try:
            out, err = proc.communicate(timeout=TIMEOUT_S)
            rc = proc.returncode
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)  # its whole group: a script's children too
            out, err = proc.communicate()
            rc = None
        return rc, out, err, sorted(os.listdir(cwd))


def help_problems(name, path):
    rc, out, err, left = call(path, "--help")
    problems = []
    if rc is None:
        problems.append(f"--help still running after {TIMEOUT_S} s (it starts work)")
    elif rc != 0:
        problems.append(f"--help exits {rc}, expected 0 (stderr: {err.strip()[-200:]!r})")
    stem = name.rsplit(".", 1)[0]
    if stem not in out:
        problems.append(f"--help's stdout does not name the program ({stem!r}): {out.strip()[:200]!r}")
    if left:
        problems.append(f"--help wrote {left} into its working folder")
    return problems


def unknown_problems(name, path, check_named):
    rc, out, err, left = call(path, UNKNOWN)
    problems = []
    if rc is None:
        problems.append(f"{UNKNOWN} still running after {TIMEOUT_S} s (it starts work)")
    elif rc != 2:
        problems.append(f"{UNKNOWN} exits {rc}, expected 2 (stderr: {err.strip()[-200:]!r})")
    if out.strip():
        problems.append(f"{UNKNOWN} printed on stdout (work started?): {out.strip()[:200]!r}")
    if check_named and UNKNOWN not in err:
        problems.append(f"{UNKNOWN}'s message does not name it: {err.strip()[-200:]!r}")
    if left:
        problems.append(f"{UNKNOWN} wrote {left} into its working folder")
    return problems


def check_program(name, path):
    skip = EXCLUDED.get(name, {})
    problems = [] if "help" in skip else help_problems(name, path)
    if "unknown" not in skip:
        problems += unknown_problems(name, path, check_named="named" not in skip)
    return problems


def main(argv):
    if len(argv) != 2 or argv[1] in ("-h", "--help"):
        print(__doc__.strip())
        return 0 if len(argv) == 2 else 2
    bin_dir = pathlib.Path(argv[1]).resolve()
    found = programs(bin_dir)
    names = {n for n, _ in found}
    failures = [f"launch_scripts/{n}: not executable" for n in unrunnable_scripts()]
    failures += [f"EXCLUDED names {n}, which is not there any more" for n in EXCLUDED if n not in names]
    if not any(p.parent == bin_dir for _, p in found):
        failures.append(f"no executables in {bin_dir}")
    for name, path in found:
        problems = check_program(name, path)
        print(f"{'FAIL' if problems else 'ok  '} {path.relative_to(path.parents[1])}"
              + (f" (exempt: {', '.join(EXCLUDED[name])})" if name in EXCLUDED else ""), flush=True)
        failures += [f"{name}: {p}" for p in problems]
    for f in failures:
        print(f"FAIL {f}")
    print(f"{len(found)} programs, {len(failures)} problems")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
