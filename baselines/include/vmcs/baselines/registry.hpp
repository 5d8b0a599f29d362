#pragma once
/// @file
/// The baseline schemes' registry rows: centralized (the paper's Sec. V-A) and
/// centralized-ompl (its routes planned by OMPL). Each is one row of
/// swarm::SchemeRegistry; registerSchemes() adds them (idempotent).

#include "vmcs/swarm/schemes.hpp"

namespace vmcs::baselines {

/// Adds the centralized schemes to @p registry unless they are there already.
void registerSchemes(swarm::SchemeRegistry& registry = swarm::SchemeRegistry::global());

}  // namespace vmcs::baselines
