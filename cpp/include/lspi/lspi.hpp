// Everything of the lspi core in one include.
#pragma once

#include "lspi/action_space.hpp"
#include "lspi/agents.hpp"
#include "lspi/chebyshev.hpp"
#include "lspi/dictionary.hpp"
#include "lspi/exploration.hpp"
#include "lspi/features.hpp"
#include "lspi/kernel.hpp"
#include "lspi/learning.hpp"
#include "lspi/sparsification.hpp"
#include "lspi/td_system.hpp"
#include "lspi/types.hpp"
#include "lspi/version.hpp"
