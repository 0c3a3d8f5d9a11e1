#pragma once
#include <string>

// What built this binary, for the provenance of every output file.

namespace crushbox {

// The repository commit at build time (12 hex digits, "-dirty" if the engine sources differed
// from it, "unknown" outside a git checkout). Kept in its own translation unit so that a new
// commit recompiles one small file.
const char* git_commit();

// The wall-clock time now, UTC, as YYYY-MM-DDThh:mm:ssZ (the provenance's timestamps).
std::string utc_now();

}  // namespace crushbox
