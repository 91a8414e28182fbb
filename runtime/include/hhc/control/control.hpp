#pragma once
// Umbrella header of the HHC control library (report chapter VI), namespace hhc::control.
#include "hhc/control/controller.hpp"
#include "hhc/control/hhc_input.hpp"
#include "hhc/control/hhc_loop.hpp"
#include "hhc/control/identifier.hpp"
#include "hhc/control/relaxation.hpp"
#include "hhc/control/synthetic_plant.hpp"
