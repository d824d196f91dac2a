#pragma once
// Foxglove's own message schemas that run.mcap uses, so that Foxglove's panels draw the
// run without configuration (sim/record/run_mcap.h).

namespace swarm::foxglove {

/// The JSON schema of foxglove.SceneUpdate (schema encoding "jsonschema"), verbatim from
/// @foxglove/schemas (see foxglove_schemas.cpp for the version).
extern const char* const kSceneUpdateJsonSchema;

}  // namespace swarm::foxglove
