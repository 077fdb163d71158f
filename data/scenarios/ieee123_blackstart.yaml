# The modified IEEE 123-bus black-start case of the paper (DESIGN.md, section
# "The modified IEEE 123-bus case"). Every value the paper leaves open is chosen here,
# with its source in the comment beside it. Times are clock times of the scenario day.
name: ieee123_blackstart
seed: 1
start: "09:00"
end: "13:00"
dt_s: 900            # 15-minute steps (paper)
horizon: 12          # 3-hour prediction horizon (paper)
gei_penetration_pct: 100   # share of houses with GEI, drawn with the seed
controller: mpc      # mpc (the paper's black-start MPC) or greedy (the baseline)
feeder: ../ieee123/ieee123_blackstart.dss   # relative to this file
profiles_dir: ..     # the data/ folder: weather/ and profiles/ below it

transmission_grid:
  bus: "150"
  s_rated_kva: 5000   # substation regulator rating in the IEEE 123 data
  returns_at: "11:45" # paper: TG recovers at 11:45 (out from the start)

limits:
  frequency_min_hz: 59.5      # IEEE 1547-2018 category III continuous-operation band edge
  frequency_max_hz: 60.5
  qss_max_deviation_hz: 0.5   # steady-state droop band
  nadir_max_deviation_hz: 0.5 # nadir must stay above 59.5 Hz
  rocof_hz_per_s: 2.0         # IEEE 1547-2018 category II RoCoF ride-through, 2.0 Hz/s
  voltage_min_pu: 0.95        # ANSI C84.1 range A (paper's figure)
  voltage_max_pu: 1.05

synchronism:                  # IEEE 1547-2018 Table 5, DER up to 500 kVA
  frequency_hz: 0.3
  voltage_pct: 10
  angle_deg: 20

gfms:   # grid-forming BESS with VSG control; 24.5 kW from the paper, the rest documented choices
  - name: BESS1
    bus: "51r"
    s_rated_kva: 24.5      # paper, Table I
    e_max_kwh: 100         # 4-hour battery at rated power (paper leaves it open)
    soc_initial: 0.9
    soc_min: 0.1
    inertia_h_s: 5.0       # virtual inertia constant H (typical VSG settings 2-10 s)
    damping_pu: 20.0       # D in pu power per pu frequency
    droop_pu: 100.0        # k_f: 1 % droop (1/0.01); D + k_f = 120 puts rated output at -0.5 Hz
    governor_tau_s: 0.5    # first-order power loop lag T_g
    v_ref_pu: 1.0
  - name: BESS2
    bus: "89r"
    s_rated_kva: 24.5      # paper, Table I
    e_max_kwh: 100         # 4-hour battery at rated power (paper leaves it open)
    soc_initial: 0.9
    soc_min: 0.1
    inertia_h_s: 5.0       # virtual inertia constant H (typical VSG settings 2-10 s)
    damping_pu: 20.0       # D in pu power per pu frequency
    droop_pu: 100.0        # k_f: 1 % droop (1/0.01); D + k_f = 120 puts rated output at -0.5 Hz
    governor_tau_s: 0.5    # first-order power loop lag T_g
    v_ref_pu: 1.0

pvs:    # grid-following PVs (paper, Table I): rated kW at their buses
  - {name: PV1, bus: "6", p_rated_kw: 24.5}
  - {name: PV2, bus: "20", p_rated_kw: 44.1}
  - {name: PV3, bus: "28", p_rated_kw: 24.5}
  - {name: PV4, bus: "43", p_rated_kw: 24.5}
  - {name: PV5, bus: "56", p_rated_kw: 24.5}
  - {name: PV6, bus: "84", p_rated_kw: 12.25}
  - {name: PV7, bus: "88", p_rated_kw: 24.5}
  - {name: PV8, bus: "106", p_rated_kw: 24.5}

switches:   # paper, Table II (its second S10, (76,77), is S11 here)
  - {name: S1, from: "13", to: "18", type: ESW}
  - {name: S2, from: "18", to: "135", type: ESW}
  - {name: S3, from: "23", to: "25", type: ESW}
  - {name: S4, from: "151", to: "300", type: ESW}
  - {name: S5, from: "51r", to: "51", type: ESW}
  - {name: S6, from: "60", to: "62", type: ESW}
  - {name: S7, from: "13", to: "152", type: SSW}
  - {name: S8, from: "60", to: "160", type: ESW}
  - {name: S9, from: "97", to: "197", type: ESW}
  - {name: S10, from: "97", to: "98", type: ESW}
  - {name: S11, from: "76", to: "77", type: ESW}
  - {name: S12, from: "86", to: "87", type: ESW}
  - {name: S13, from: "89r", to: "89", type: ESW}
  - {name: S14, from: "150r", to: "150", type: SSW}

blocks:     # DESIGN.md's B1..B11, plus the source-only blocks of the two GFMs and the TG
  - name: B1
    buses: ["1", "2", "3", "4", "5", "6", "7", "8", "9", "10", "11", "12", "13", "14", "15", "16", "17", "34", "149", "150r", "9r"]
  - name: B2
    buses: ["18", "19", "20", "21", "22", "23", "24"]
  - name: B3
    buses: ["25", "26", "27", "28", "29", "30", "31", "32", "33", "250", "25r"]
  - name: B4
    buses: ["35", "36", "37", "38", "39", "40", "41", "42", "43", "44", "45", "46", "47", "48", "49", "50", "51", "135", "151"]
  - name: B5
    buses: ["62", "63", "64", "65", "66"]
  - name: B6
    buses: ["52", "53", "54", "55", "56", "57", "58", "59", "60", "61", "152", "61s", "610"]
  - name: B7
    buses: ["101", "102", "103", "104", "105", "106", "107", "108", "109", "110", "111", "112", "113", "114", "197", "300"]
  - name: B8
    buses: ["77", "78", "79", "80", "81", "82", "83", "84", "85"]
  - name: B9
    buses: ["67", "68", "69", "70", "71", "72", "73", "74", "75", "76", "86", "97", "160", "160r"]
  - name: B10
    buses: ["98", "99", "100", "450"]
  - name: B11
    buses: ["87", "88", "89", "90", "91", "92", "93", "94", "95", "96"]
  - name: G1
    buses: ["51r"]
  - name: G2
    buses: ["89r"]
  - name: TG
    buses: ["150"]

houses:     # one house per load bus of the IEEE 123 feeder; id = bus number
  - {id: 1, bus: "1", phases: [1]}
  - {id: 2, bus: "2", phases: [2]}
  - {id: 4, bus: "4", phases: [3]}
  - {id: 5, bus: "5", phases: [3]}
  - {id: 6, bus: "6", phases: [3]}
  - {id: 7, bus: "7", phases: [1]}
  - {id: 9, bus: "9", phases: [1]}
  - {id: 10, bus: "10", phases: [1]}
  - {id: 11, bus: "11", phases: [1]}
  - {id: 12, bus: "12", phases: [2]}
  - {id: 16, bus: "16", phases: [3]}
  - {id: 17, bus: "17", phases: [3]}
  - {id: 19, bus: "19", phases: [1]}
  - {id: 20, bus: "20", phases: [1]}
  - {id: 22, bus: "22", phases: [2]}
  - {id: 24, bus: "24", phases: [3]}
  - {id: 28, bus: "28", phases: [1]}
  - {id: 29, bus: "29", phases: [1]}
  - {id: 30, bus: "30", phases: [3]}
  - {id: 31, bus: "31", phases: [3]}
  - {id: 32, bus: "32", phases: [3]}
  - {id: 33, bus: "33", phases: [1]}
  - {id: 34, bus: "34", phases: [3]}
  - {id: 35, bus: "35", phases: [1, 2]}
  - {id: 37, bus: "37", phases: [1]}
  - {id: 38, bus: "38", phases: [2]}
  - {id: 39, bus: "39", phases: [2]}
  - {id: 41, bus: "41", phases: [3]}
  - {id: 42, bus: "42", phases: [1]}
  - {id: 43, bus: "43", phases: [2]}
  - {id: 45, bus: "45", phases: [1]}
  - {id: 46, bus: "46", phases: [1]}
  - {id: 47, bus: "47", phases: [1, 2, 3]}
  - {id: 48, bus: "48", phases: [1, 2, 3]}
  - {id: 49, bus: "49", phases: [1, 2, 3]}
  - {id: 50, bus: "50", phases: [3]}
  - {id: 51, bus: "51", phases: [1]}
  - {id: 52, bus: "52", phases: [1]}
  - {id: 53, bus: "53", phases: [1]}
  - {id: 55, bus: "55", phases: [1]}
  - {id: 56, bus: "56", phases: [2]}
  - {id: 58, bus: "58", phases: [2]}
  - {id: 59, bus: "59", phases: [2]}
  - {id: 60, bus: "60", phases: [1]}
  - {id: 62, bus: "62", phases: [3]}
  - {id: 63, bus: "63", phases: [1]}
  - {id: 64, bus: "64", phases: [2]}
  - {id: 65, bus: "65", phases: [1, 2, 3]}
  - {id: 66, bus: "66", phases: [3]}
  - {id: 68, bus: "68", phases: [1]}
  - {id: 69, bus: "69", phases: [1]}
  - {id: 70, bus: "70", phases: [1]}
  - {id: 71, bus: "71", phases: [1]}
  - {id: 73, bus: "73", phases: [3]}
  - {id: 74, bus: "74", phases: [3]}
  - {id: 75, bus: "75", phases: [3]}
  - {id: 76, bus: "76", phases: [1, 2, 3]}
  - {id: 77, bus: "77", phases: [2]}
  - {id: 79, bus: "79", phases: [1]}
  - {id: 80, bus: "80", phases: [2]}
  - {id: 82, bus: "82", phases: [1]}
  - {id: 83, bus: "83", phases: [3]}
  - {id: 84, bus: "84", phases: [3]}
  - {id: 85, bus: "85", phases: [3]}
  - {id: 86, bus: "86", phases: [2]}
  - {id: 87, bus: "87", phases: [2]}
  - {id: 88, bus: "88", phases: [1]}
  - {id: 90, bus: "90", phases: [2]}
  - {id: 92, bus: "92", phases: [3]}
  - {id: 94, bus: "94", phases: [1]}
  - {id: 95, bus: "95", phases: [2]}
  - {id: 96, bus: "96", phases: [2]}
  - {id: 98, bus: "98", phases: [1]}
  - {id: 99, bus: "99", phases: [2]}
  - {id: 100, bus: "100", phases: [3]}
  - {id: 102, bus: "102", phases: [3]}
  - {id: 103, bus: "103", phases: [3]}
  - {id: 104, bus: "104", phases: [3]}
  - {id: 106, bus: "106", phases: [2]}
  - {id: 107, bus: "107", phases: [2]}
  - {id: 109, bus: "109", phases: [1]}
  - {id: 111, bus: "111", phases: [1]}
  - {id: 112, bus: "112", phases: [1]}
  - {id: 113, bus: "113", phases: [1]}
  - {id: 114, bus: "114", phases: [1]}

mpc:                      # the black-start MPC's solver (CBC)
  time_limit_s: 45         # per step; the incumbent is kept when it is reached
  rel_gap: 0.005
  threads: 2
  frequency_margin: 0.03   # plan RoCoF, nadir, QSS and the band within 97 % of the limits,
  mismatch_base_kw: 1.0    # for every realized step within this of the planned one (AC losses,
                           # GEI batteries at a limit) plus 3 sigma of the houses' summed
  passive_error_frac: 0.05 # errors: passive forecasts (each within +-5 %) and GEI meters off
  gei_residual_kw: 0.0     # their dispatch (measured 0.05 kW each; off: docs/frequency.md)
  mismatch_sigmas: 3
  capacity_margin: 0.15    # plan each GFM phase within 85 % of its rating (LinDist3Flow ignores
                           # losses and the mutual coupling that moves power between phases)

runtime:
  startup_deadline_s: 90   # all participants ready
  phase_deadline_s: 60     # ranges and operation (house solves)
  plan_deadline_s: 180     # the utility's plan (MPC time limit plus margin)
  pacing_s: 0              # wall seconds per step for live demos (0 = as fast as possible)
