// The sampling options of the commands that compute candidate sets (`cell`,
// and `build` once it exists): one option per visibility::SamplingConfig
// field, with the field's default, checked by SamplingConfig::validate()
// in the options' own names.
#pragma once

#include <CLI/CLI.hpp>

#include "visibility/sampling.h"

namespace rc5d::app {

// Adds --sample-depth, --min-sample-depth, --sample-depth-fall,
// --resolution, --min-resolution, --resolution-fall, --tiles,
// --error-threshold, --point-depth and --minor-depth-drop to `command`,
// writing into `config` (whose values are the defaults shown).
void add_sampling_options(CLI::App& command, visibility::SamplingConfig& config);

// config.validate(), its kBadInput error rewritten to name the option
// ("--resolution: must be a power of two from --tiles (4) to 4096, not 48").
void validate_sampling_options(const visibility::SamplingConfig& config);

}  // namespace rc5d::app
