// SPDX-License-Identifier: MIT
// Kiip's umbrella header: everything a host needs, from markers in to a solved skeleton
// out, plus the synthetic actor (Kiip<>'s default reader). Include single headers instead to
// keep compile times down (kiip/pipeline.hpp with your own reader skips the actor); file
// formats (kiip/io/*.hpp) are not included here.
#pragma once

#include "kiip/version.hpp"
#include "kiip/config.hpp"
#include "kiip/core/limb_state.hpp"
#include "kiip/core/marker.hpp"
#include "kiip/core/quality.hpp"
#include "kiip/core/scalar_traits.hpp"
#include "kiip/core/status.hpp"
#include "kiip/core/types.hpp"
#include "kiip/topology/presets.hpp"
#include "kiip/topology/runtime.hpp"
#include "kiip/topology/spec.hpp"
#include "kiip/topology/traits.hpp"
#include "kiip/rotation/rotation.hpp"
#include "kiip/convention/convention.hpp"
#include "kiip/calibration/calibrate.hpp"
#include "kiip/solve/solver.hpp"
#include "kiip/synth/actor.hpp"
#include "kiip/synth/synthetic_reader.hpp"
#include "kiip/log/log.hpp"
#include "kiip/pipeline.hpp"
