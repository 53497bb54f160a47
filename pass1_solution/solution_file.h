// The pass-1 solution on disk: a versioned, checksummed binary file holding the patches,
// element trees, clusters, radiosity, irradiance, links, volume elements, settings, statistics and a hash
// of the scene it was computed for (hashSceneForPass1).
//
// Layout (little-endian): "TWOPASS1" | u32 version | u32 0 | u64 payload bytes |
// u64 payload checksum | payload. Pass 1 is view-independent, so one file serves every
// frame of a batch.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "pass1_solution/pass1_solution.h"

namespace twopass {

class RenderScene;

// 2: links may carry kLinkCaustic (a version-1 file has no links for that light).
// 3: kLinkCaustic also covers light that curved glass bent (SpecularChain::undeviated); pass 2
//    would count that light twice from a version-2 file.
// 4: the scene hash covers normals, samplers and media; every setting and the incremental
//    plan's statistics are stored (issue 26); the unshot radiosity of a pass 1 that stopped in
//    its incremental phase (pass 2 would miss the light still to come of it).
// 5: participating media (issue 24): the volume elements with their scattered power, links to
//    and from them, and the power absorbed in media; a version-4 file knows no media.
// 6: each volume element's light flow (Pass1Solution::volumeFlow): a version-5 file's media
//    scatter isotropically, 16% too dim towards a camera facing sunbeams in forward dust.
inline constexpr uint32_t kSolutionFileVersion = 6;

// Writes atomically (a temporary file renamed into place). Throws SystemError on I/O failure.
void saveSolution(const Pass1Solution& solution, const std::filesystem::path& file);

// Reads and validates a solution for `scene`. Throws InputError naming the file when it is
// missing, truncated, corrupt (checksum, out-of-range indices), of another version, or
// was computed for another scene.
Pass1Solution loadSolution(const std::filesystem::path& file, const RenderScene& scene);
// The same from the bytes of a file; `name` is the file named in the messages.
Pass1Solution readSolution(const std::vector<unsigned char>& bytes, const std::string& name, const RenderScene& scene);

// What `twopass info FILE` shows of a solution without its scene: the settings it was
// computed with and how it ended.
struct SolutionSummary {
  uint32_t version = 0;
  uint64_t sceneHash = 0;
  Pass1Settings settings;
  Pass1Statistics statistics;
  uint64_t volumeElements = 0, volumeLeaves = 0;
};
// True when the file begins with a solution's magic bytes.
bool looksLikeSolutionFile(const std::filesystem::path& file);
// Checks the header and checksum as loadSolution does (throws InputError naming the file).
SolutionSummary readSolutionSummary(const std::filesystem::path& file);

// A file's bytes around `payload`: the header with its version, size and checksum (for the
// fuzzer and the tests, which make files the checksum lets through).
std::vector<unsigned char> solutionFileAround(const unsigned char* payload, size_t bytes);

}  // namespace twopass
