// Writing and reading rendered images: OpenEXR (linear float, every layer, metadata) and
// PNG (8-bit through an OpenColorIO view, see display_transform.h).
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>

#include "image/display_transform.h"
#include "image/rendered_image.h"

namespace twopass {

// InputError for an unsupported extension (only .exr and .png, any case), a path naming a
// directory, or a missing or unwritable directory. Call before rendering so a bad -o fails
// early.
void validateOutputPath(const std::filesystem::path& path);

// Writes by extension. EXR: 32-bit float, zip compression; beauty channels R, G, B, A, other
// layers "layer.channel" (a layer of one channel named like the layer, e.g. "Z", is written
// as that bare channel); each metadata pair as string attribute "twopass:<key>". PNG: the
// beauty RGB through `display` (no alpha: the picture as seen), metadata as text chunks.
// Atomic: encoded in memory (OIIO picks the format by the extension), written to a hidden
// temporary file in the same folder (same extension), flushed to disk, then renamed over
// `path`; an existing file is only ever replaced by a complete one. InputError for a bad path, view or config (before any file is
// created); SystemError when writing fails, after removing the temporary file.
// std::invalid_argument when the image itself is malformed (a bug in the caller).
void writeImage(const RenderedImage& image, const std::filesystem::path& path, const DisplaySettings& display);

// The file writing of writeImage for any bytes (e.g. a report page): a hidden temporary sibling
// of the same extension, flushed to disk, renamed over `path`. SystemError when writing fails,
// after removing the temporary file; the folder must exist.
void writeFileAtomically(const std::filesystem::path& path, const std::vector<unsigned char>& bytes);

// Removes the temporary files that writes of `path` killed before their rename (SIGKILL,
// power loss) left in its folder; returns how many. A temporary that a live writer holds
// (writeImage locks it until its rename), or that was written in the last few seconds, is
// left alone, so this is safe while other processes write `path` (overlapping farm tasks).
size_t removeTemporarySiblings(const std::filesystem::path& path);

// EXR: every channel as float, grouped back into layers (bare R, G, B, A -> layer ""; another
// bare channel c -> layer c with channel c; "a.b.c" -> layer "a.b", channel "c"); the beauty
// layer comes first, the others in the file's channel order (EXR stores channels sorted, so
// the order of layers, and of channels within a layer, follows OpenEXR's ordering rather than
// the writer's). PNG: the beauty only, values as stored scaled to [0, 1]
// (no inverse of a view transform: tone mapping is not invertible); grey becomes R = G = B.
// Metadata: every string attribute "twopass:<key>", in the file's order. InputError for a
// missing or unreadable file, one that is neither OpenEXR nor PNG (by its first bytes), or a
// header claiming more than 65536 a side, 1024 channels or half the machine's memory.
RenderedImage readImage(const std::filesystem::path& path);
// The same from bytes in memory (the fuzzer's entry); `name` is for messages.
RenderedImage readImageFromMemory(const unsigned char* bytes, size_t size, const std::string& name);

// The metadata alone (as readImage returns it), from the file's header without decoding the
// pixels. InputError for a missing or unreadable file.
std::vector<std::pair<std::string, std::string>> readImageMetadata(const std::filesystem::path& path);

}  // namespace twopass
