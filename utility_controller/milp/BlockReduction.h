#pragma once
// The black-start input with every bus block collapsed to one bus, for the fast first
// pass of the two-stage solve (BlackStartPlanner).
//
// Only the switch lines remain, between their blocks' buses; houses, PVs, GFMs and the
// TG move to their block's bus with their phases. LinDist3Flow is lossless, so each
// block's per-phase power balance, every source's per-phase P and Q, and all frequency,
// energy, switching and energization rows are exactly those of the full model; what is
// gone is the voltage drop along lines inside blocks (and regulators, transformers) and
// those lines' ratings. Every full-model solution therefore maps to a collapsed one of
// the same objective: the collapsed optimum bounds the full one from above, and its
// integer decisions, fixed in the full model, give a full plan, checked by an LP. A GFM
// or the TG on a bus with fewer phases than its block would gain phases: still a
// relaxation.
//
// What the full network adds, measured on the IEEE 123 case: the GFMs hold one voltage
// on all three phases (Drop_voltage), so once two GFMs share an island the per-phase
// drops along the path between them must agree; that cost 0.8 % of the restored energy
// at 09:00. Keeping exactly those paths (every bus on a tree path between two switch
// ends or sources, 47 of 133 buses) was tried: it is as slow as the full model (CBC
// stalls at the root), so the coupling stays in the second stage.
#include "utility_controller/milp/BlackStartInput.h"

namespace gei::milp {

BlackStartInput collapseToBlocks(const BlackStartInput& in);

}  // namespace gei::milp
