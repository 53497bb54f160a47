#include "pass1_solution/solution_file.h"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <string>
#include <type_traits>
#include <vector>

#include "core/error.h"
#include "core/rng.h"
#include "pass1_solution/volume_march.h"
#include "scene/render_scene.h"

namespace twopass {
namespace {

constexpr char kMagic[8] = {'T', 'W', 'O', 'P', 'A', 'S', 'S', '1'};
constexpr size_t kHeaderBytes = 8 + 4 + 4 + 8 + 8;

constexpr uint64_t kChecksumSeed = 0x5eed'5011'7100'0001ull;

uint64_t checksum(const unsigned char* data, size_t bytes) {
  uint64_t h = kChecksumSeed ^ bytes;
  size_t i = 0;
  for (; i + 8 <= bytes; i += 8) {
    uint64_t w;
    std::memcpy(&w, data + i, 8);
    h = mix64(h ^ w);
  }
  for (; i < bytes; ++i) h = mix64(h ^ data[i]);
  return h;
}

// Appends fields one by one (never whole structs: no padding bytes reach the file). Without a
// stream it only counts the bytes; with one it streams them through a small buffer and
// computes checksum() on the fly. The country kitchen's payload is 191 MB: building it in one
// growing vector cost about 1.4 s, mostly page faults.
class Writer {
 public:
  Writer() = default;  // counting only
  // totalBytes: the payload size (checksum() is seeded with it).
  Writer(std::ostream& out, uint64_t totalBytes) : out_(&out), hash_(kChecksumSeed ^ totalBytes), buffer_(kBufferBytes) {}
  template <typename T>
  void put(const T& value) {
    static_assert(std::is_arithmetic_v<T>);
    size_ += sizeof(T);
    if (!out_) return;
    if (kBufferBytes - used_ < sizeof(T)) flush(false);
    std::memcpy(buffer_.data() + used_, &value, sizeof(T));
    used_ += sizeof(T);
  }
  void put(Vec3 v) { put(v.x), put(v.y), put(v.z); }
  void put(Vec2 v) { put(v.x), put(v.y); }
  uint64_t size() const { return size_; }
  // Writes what is buffered; returns the checksum of everything put.
  uint64_t finish() {
    if (out_) flush(true);
    return hash_;
  }

 private:
  static constexpr size_t kBufferBytes = size_t(1) << 20;
  // Checksums and writes whole 8-byte words (all bytes when `last`), keeping the rest.
  void flush(bool last) {
    const size_t whole = used_ / 8 * 8;
    for (size_t i = 0; i < whole; i += 8) {
      uint64_t w;
      std::memcpy(&w, buffer_.data() + i, 8);
      hash_ = mix64(hash_ ^ w);
    }
    if (last)
      for (size_t i = whole; i < used_; ++i) hash_ = mix64(hash_ ^ buffer_[i]);
    const size_t written = last ? used_ : whole;
    out_->write(reinterpret_cast<const char*>(buffer_.data()), std::streamsize(written));
    std::memmove(buffer_.data(), buffer_.data() + written, used_ - written);
    used_ -= written;
  }
  std::ostream* out_ = nullptr;
  uint64_t size_ = 0;
  uint64_t hash_ = 0;
  std::vector<unsigned char> buffer_;
  size_t used_ = 0;
};

class Reader {
 public:
  Reader(const unsigned char* data, size_t size, const std::string& file) : p_(data), end_(data + size), file_(file) {}
  template <typename T>
  T get() {
    static_assert(std::is_arithmetic_v<T>);
    if (size_t(end_ - p_) < sizeof(T)) fail("truncated");
    T value;
    std::memcpy(&value, p_, sizeof(T));
    p_ += sizeof(T);
    return value;
  }
  Vec3 vec3() { const float x = get<float>(), y = get<float>(), z = get<float>(); return {x, y, z}; }
  Vec2 vec2() { const float x = get<float>(), y = get<float>(); return {x, y}; }
  // A count of items of at least `itemBytes` each: rejects counts the rest cannot hold.
  uint64_t count(size_t itemBytes) {
    const uint64_t n = get<uint64_t>();
    if (n > uint64_t(end_ - p_) / std::max<size_t>(itemBytes, 1)) fail("truncated or corrupt (bad count)");
    return n;
  }
  bool atEnd() const { return p_ == end_; }
  void skip(uint64_t bytes) {
    if (bytes > uint64_t(end_ - p_)) fail("truncated");
    p_ += bytes;
  }
  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(file_ + ": pass-1 solution file " + what);
  }

 private:
  const unsigned char* p_;
  const unsigned char* end_;
  std::string file_;
};

// Every setting that changes the solution (threads do not: pass 1 is deterministic across
// thread counts under a particle budget).
void writeSettings(Writer& w, const Pass1Settings& s) {
  w.put(s.particles), w.put(s.timeBudgetSeconds), w.put(s.incrementalTimeBudgetSeconds), w.put(s.convergence);
  w.put(s.eps), w.put(s.minAreaFraction), w.put(s.seed), w.put(s.particlesPerIteration);
  w.put(s.incrementalParticleShare), w.put(s.timedParticlesPerIteration), w.put(uint8_t(s.timedIterationsCoverPatches));
  w.put(s.incrementalUnshotFraction), w.put(s.maxIterations);
  w.put(int32_t(s.maxSpecularDepth)), w.put(uint8_t(s.useClusters)), w.put(s.maxLinksPerElement);
  w.put(s.memoryLimitBytes);
}

Pass1Settings readSettings(Reader& r) {
  Pass1Settings s;
  s.particles = r.get<uint64_t>();
  s.timeBudgetSeconds = r.get<double>();
  s.incrementalTimeBudgetSeconds = r.get<double>();
  s.convergence = r.get<double>();
  s.eps = r.get<float>();
  s.minAreaFraction = r.get<float>();
  s.seed = r.get<uint64_t>();
  s.particlesPerIteration = r.get<uint64_t>();
  s.incrementalParticleShare = r.get<double>();
  s.timedParticlesPerIteration = r.get<uint64_t>();
  s.timedIterationsCoverPatches = r.get<uint8_t>() != 0;
  s.incrementalUnshotFraction = r.get<double>();
  s.maxIterations = r.get<uint32_t>();
  s.maxSpecularDepth = r.get<int32_t>();
  s.useClusters = r.get<uint8_t>() != 0;
  s.maxLinksPerElement = r.get<uint32_t>();
  s.memoryLimitBytes = r.get<uint64_t>();
  return s;
}

void writeStatistics(Writer& w, const Pass1Statistics& s) {
  w.put(s.iterations), w.put(s.incrementalIterations), w.put(s.particles), w.put(s.seconds), w.put(s.emittedPower);
  w.put(s.absorbedPower), w.put(s.escapedPower), w.put(s.unshotPower), w.put(s.unshotFraction);
  w.put(s.relativeStandardError), w.put(s.linksMergedIntoParents);
  w.put(s.unshotDecay), w.put(s.incrementalIterationsLeft), w.put(s.incrementalParticlesLeft);
  w.put(s.incrementalMinimumParticles);
}

Pass1Statistics readStatistics(Reader& r) {
  Pass1Statistics s;
  s.iterations = r.get<uint32_t>();
  s.incrementalIterations = r.get<uint32_t>();
  s.particles = r.get<uint64_t>();
  s.seconds = r.get<double>();
  s.emittedPower = r.get<double>();
  s.absorbedPower = r.get<double>();
  s.escapedPower = r.get<double>();
  s.unshotPower = r.get<double>();
  s.unshotFraction = r.get<double>();
  s.relativeStandardError = r.get<double>();
  s.linksMergedIntoParents = r.get<uint64_t>();
  s.unshotDecay = r.get<double>();
  s.incrementalIterationsLeft = r.get<uint32_t>();
  s.incrementalParticlesLeft = r.get<uint64_t>();
  s.incrementalMinimumParticles = r.get<uint64_t>();
  return s;
}

void writePayload(Writer& w, const Pass1Solution& s) {
  w.put(s.sceneHash);
  writeSettings(w, s.settings);
  writeStatistics(w, s.statistics);
  const ElementHierarchy& h = s.hierarchy;
  w.put(h.totalDiffuseArea());
  w.put(uint64_t(h.patches().size()));
  for (const Patch& p : h.patches()) {
    w.put(p.origin), w.put(p.edge1), w.put(p.edge2), w.put(p.normal), w.put(p.area);
    w.put(p.triangles[0]), w.put(p.triangles[1]), w.put(p.material), w.put(uint8_t(p.isQuad)), w.put(uint8_t(p.diffuse));
    w.put(p.albedo), w.put(p.frontExitance), w.put(p.backExitance);
  }
  w.put(uint64_t(h.elements().size()));
  for (const SurfaceElement& e : h.elements()) {
    w.put(e.o), w.put(e.e1), w.put(e.e2), w.put(e.area), w.put(e.patch), w.put(e.parent), w.put(e.firstChild);
    w.put(e.level), w.put(e.backSide), w.put(e.gradientSplit);
  }
  w.put(uint64_t(h.backRoots().size()));
  for (uint32_t b : h.backRoots()) w.put(b);
  w.put(uint64_t(h.clusters().size()));
  for (const Cluster& c : h.clusters()) {
    w.put(c.firstPatch), w.put(c.patchCount), w.put(c.parent), w.put(c.firstChild), w.put(c.area);
    w.put(c.albedoLuminance);
  }
  w.put(uint64_t(h.clusterPatchOrder().size()));
  for (uint32_t p : h.clusterPatchOrder()) w.put(p);
  for (size_t i = 0; i < h.elements().size(); ++i) w.put(s.radiosity[i]), w.put(s.irradiance[i]);
  w.put(uint64_t(s.links.size()));
  for (const Link& l : s.links.all()) {
    w.put(l.receiver.bits), w.put(l.source.bits), w.put(l.power), w.put(l.hits), w.put(l.flags);
  }
  w.put(uint64_t(s.unshotRadiosity.size()));
  for (const Rgb& u : s.unshotRadiosity) w.put(u);
  // Version 5, after everything version 4 held (so a scene without media writes the same
  // bytes up to here): absorption in media, the volume elements and their scattered power.
  w.put(s.statistics.absorbedInMediaPower);
  const VolumeElements& v = s.volumes;
  w.put(uint64_t(v.roots().size()));
  for (uint32_t root : v.roots()) w.put(root);
  w.put(uint64_t(v.size()));
  for (size_t i = 0; i < v.size(); ++i) {
    const VolumeElement& e = v.elements()[i];
    w.put(e.lower), w.put(e.upper), w.put(e.medium), w.put(e.parent), w.put(e.firstChild), w.put(e.level);
    w.put(s.volumePower[i]);
    w.put(i < s.volumeFlow.size() ? s.volumeFlow[i] : Vec3(0.0f));  // version 6
  }
}

// Bytes per item of each block of the payload (what writePayload puts).
constexpr size_t kPatchBytes = 4 * 12 + 4 + 3 * 4 + 2 + 3 * 12, kElementBytes = 3 * 8 + 4 + 3 * 4 + 3;
constexpr size_t kClusterBytes = 6 * 4, kLinkBytes = 4 + 4 + 12 + 4 + 1, kVolumeBytes = 2 * 12 + 3 * 4 + 1 + 12 + 12;

}  // namespace

namespace {

// What the last failed call said (streams keep no error of their own).
std::string lastError() { return errno != 0 ? std::strerror(errno) : "input/output error"; }

}  // namespace

void saveSolution(const Pass1Solution& s, const std::filesystem::path& file) {
  Writer counter;
  writePayload(counter, s);
  const std::filesystem::path temporary = file.string() + ".partial";
  // A full disk, a quota or a file-size limit: the temporary goes, an existing file stays.
  auto fail = [&](const std::string& what) {
    std::error_code ignored;
    std::filesystem::remove(temporary, ignored);
    throw SystemError(file.string() + ": " + what);
  };
  {
    errno = 0;
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) throw SystemError(file.string() + ": cannot write the pass-1 solution (creating " +
                                temporary.string() + ": " + lastError() + ")");
    // The header holds the checksum: a placeholder now, the real one after the payload.
    unsigned char header[kHeaderBytes] = {};
    out.write(reinterpret_cast<const char*>(header), std::streamsize(kHeaderBytes));
    Writer w(out, counter.size());
    writePayload(w, s);
    const uint64_t sum = w.finish();
    const uint32_t version = kSolutionFileVersion, reserved = 0;
    const uint64_t payloadBytes = counter.size();
    std::memcpy(header, kMagic, 8);
    std::memcpy(header + 8, &version, 4);
    std::memcpy(header + 12, &reserved, 4);
    std::memcpy(header + 16, &payloadBytes, 8);
    std::memcpy(header + 24, &sum, 8);
    out.seekp(0);
    out.write(reinterpret_cast<const char*>(header), std::streamsize(kHeaderBytes));
    if (!out) fail("writing the pass-1 solution failed (" + lastError() + ")");
    // close() writes what the stream still buffers: only then is a full disk certain to show.
    errno = 0;
    out.close();
    if (!out) fail("writing the pass-1 solution failed (" + lastError() + ")");
  }
  std::error_code error;
  std::filesystem::rename(temporary, file, error);
  if (error) fail("cannot move the pass-1 solution into place: " + error.message());
}

std::vector<unsigned char> solutionFileAround(const unsigned char* payload, size_t bytes) {
  std::vector<unsigned char> file(kHeaderBytes + bytes);
  const uint32_t version = kSolutionFileVersion, reserved = 0;
  const uint64_t payloadBytes = bytes, sum = checksum(payload, bytes);
  std::memcpy(file.data(), kMagic, 8);
  std::memcpy(file.data() + 8, &version, 4);
  std::memcpy(file.data() + 12, &reserved, 4);
  std::memcpy(file.data() + 16, &payloadBytes, 8);
  std::memcpy(file.data() + 24, &sum, 8);
  if (bytes) std::memcpy(file.data() + kHeaderBytes, payload, bytes);
  return file;
}

namespace {

// Checks the header (magic, version, size, checksum); returns a reader over the payload.
Reader payloadReader(const std::vector<unsigned char>& bytes, const std::string& name) {
  Reader header(bytes.data(), bytes.size(), name);
  if (bytes.size() < kHeaderBytes) header.fail("truncated (no header)");
  if (std::memcmp(bytes.data(), kMagic, 8) != 0) header.fail("is not a twopass pass-1 solution (bad magic)");
  for (int i = 0; i < 8; ++i) header.get<char>();
  const uint32_t version = header.get<uint32_t>();
  if (version != kSolutionFileVersion)
    header.fail("has version " + std::to_string(version) + ", this build reads version " +
                std::to_string(kSolutionFileVersion) + ": recompute pass 1");
  header.get<uint32_t>();
  const uint64_t payloadBytes = header.get<uint64_t>();
  const uint64_t expectedChecksum = header.get<uint64_t>();
  if (payloadBytes != bytes.size() - kHeaderBytes) header.fail("truncated (payload size mismatch)");
  const unsigned char* payload = bytes.data() + kHeaderBytes;
  if (checksum(payload, payloadBytes) != expectedChecksum) header.fail("is corrupt (checksum mismatch)");
  return Reader(payload, payloadBytes, name);
}

std::vector<unsigned char> readWholeFile(const std::filesystem::path& file) {
  const std::string name = file.string();
  std::ifstream in(file, std::ios::binary | std::ios::ate);
  if (!in) throw InputError(name + ": cannot open the pass-1 solution file");
  // One read into a buffer of the file's size: through istreambuf_iterator the country
  // kitchen's 191 MB took about 1.5 s (a byte at a time into a vector that kept growing).
  const std::streamoff fileBytes = in.tellg();
  if (fileBytes < 0) throw InputError(name + ": cannot read the pass-1 solution file");
  std::vector<unsigned char> bytes(static_cast<size_t>(fileBytes));
  in.seekg(0);
  if (!in.read(reinterpret_cast<char*>(bytes.data()), std::streamsize(bytes.size())))
    throw InputError(name + ": cannot read the pass-1 solution file");
  return bytes;
}

}  // namespace

Pass1Solution loadSolution(const std::filesystem::path& file, const RenderScene& scene) {
  return readSolution(readWholeFile(file), file.string(), scene);
}

bool looksLikeSolutionFile(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  char magic[8] = {};
  return in.read(magic, 8) && std::memcmp(magic, kMagic, 8) == 0;
}

SolutionSummary readSolutionSummary(const std::filesystem::path& file) {
  const std::vector<unsigned char> bytes = readWholeFile(file);
  Reader r = payloadReader(bytes, file.string());
  SolutionSummary summary;
  summary.version = kSolutionFileVersion;
  summary.sceneHash = r.get<uint64_t>();
  summary.settings = readSettings(r);
  summary.statistics = readStatistics(r);
  // Skims the blocks (their counts and fixed item sizes) to the volume block at the end.
  r.get<float>();
  const uint64_t patches = r.count(kPatchBytes);
  r.skip(patches * kPatchBytes);
  const uint64_t elements = r.count(kElementBytes);
  r.skip(elements * kElementBytes);
  r.skip(r.count(4) * 4);
  r.skip(r.count(kClusterBytes) * kClusterBytes);
  r.skip(r.count(4) * 4);
  r.skip(elements * 24);
  r.skip(r.count(kLinkBytes) * kLinkBytes);
  r.skip(r.count(12) * 12);
  summary.statistics.absorbedInMediaPower = r.get<double>();
  r.skip(r.count(4) * 4);
  summary.volumeElements = r.count(kVolumeBytes);
  for (uint64_t i = 0; i < summary.volumeElements; ++i) {
    r.skip(2 * 12 + 2 * 4);
    summary.volumeLeaves += r.get<uint32_t>() == kNoIndex ? 1 : 0;
    r.skip(1 + 12);
  }
  return summary;
}

namespace {

// The volume block: roots per medium of the scene, elements with valid indices, one medium
// per tree, children inside their parent.
void readVolumes(Reader& r, Pass1Solution& s, const RenderScene& scene) {
  VolumeElements& v = s.volumes;
  auto& roots = v.mutableRoots();
  roots.resize(r.count(4));
  for (uint32_t& root : roots) root = r.get<uint32_t>();
  const size_t media = scene.description().media.size();
  if (!roots.empty() && roots.size() != media) r.fail("is corrupt (volume roots do not match the scene's media)");
  auto& elements = v.mutableElements();
  elements.resize(r.count(kVolumeBytes));
  s.volumePower.resize(elements.size());
  s.volumeFlow.resize(elements.size());
  const Bounds3 sceneBounds = scene.bounds();
  for (size_t i = 0; i < elements.size(); ++i) {
    VolumeElement& e = elements[i];
    e.lower = r.vec3(), e.upper = r.vec3();
    e.medium = r.get<uint32_t>(), e.parent = r.get<uint32_t>(), e.firstChild = r.get<uint32_t>();
    e.level = r.get<uint8_t>();
    s.volumePower[i] = r.vec3();
    s.volumeFlow[i] = r.vec3();
    const bool finiteBox = std::isfinite(e.lower.x) && std::isfinite(e.lower.y) && std::isfinite(e.lower.z) &&
                           std::isfinite(e.upper.x) && std::isfinite(e.upper.y) && std::isfinite(e.upper.z);
    if (!finiteBox || !(e.lower.x <= e.upper.x && e.lower.y <= e.upper.y && e.lower.z <= e.upper.z))
      r.fail("is corrupt (a volume element's box is not finite or inside out)");
    // Pass 1 builds every box inside the scene's bounds (volume_elements.h).
    const Vec3 pad = sceneBounds.diagonal() * 0.01f + Vec3(1e-3f);
    const Vec3 low = sceneBounds.lower - pad, high = sceneBounds.upper + pad;
    if (!(e.lower.x >= low.x && e.lower.y >= low.y && e.lower.z >= low.z && e.upper.x <= high.x &&
          e.upper.y <= high.y && e.upper.z <= high.z))
      r.fail("is corrupt (a volume element's box lies outside the scene)");
    if (!(length(s.volumeFlow[i]) <= 1.001f)) r.fail("is corrupt (a volume element's light flow is longer than 1)");
    if (e.medium >= media || (e.parent != kNoIndex && e.parent >= elements.size()) ||
        (e.firstChild != kNoIndex && (e.firstChild <= i || uint64_t(e.firstChild) + 8 > elements.size())))
      r.fail("is corrupt (volume element index out of range)");
  }
  for (size_t m = 0; m < roots.size(); ++m)
    if (roots[m] != kNoIndex && (roots[m] >= elements.size() || elements[roots[m]].medium != m ||
                                 elements[roots[m]].parent != kNoIndex))
      r.fail("is corrupt (volume root)");
  for (const VolumeElement& e : elements)
    if (e.firstChild != kNoIndex)
      for (uint32_t k = 0; k < 8; ++k)
        if (elements[e.firstChild + k].medium != e.medium) r.fail("is corrupt (volume element tree)");
  v.rebuildMediumTables(scene);
}

}  // namespace

Pass1Solution readSolution(const std::vector<unsigned char>& bytes, const std::string& name, const RenderScene& scene) {
  Reader r = payloadReader(bytes, name);
  Pass1Solution s;
  s.sceneHash = r.get<uint64_t>();
  if (s.sceneHash != hashSceneForPass1(scene))
    r.fail("was computed for another scene (its geometry, normals, texture coordinates, materials, textures, "
           "lights or media differ): recompute pass 1 for this scene");
  s.settings = readSettings(r);
  s.statistics = readStatistics(r);
  ElementHierarchy& h = s.hierarchy;
  h.setTotalDiffuseArea(r.get<float>());
  const size_t triangles = scene.triangleCount();
  auto& patches = h.mutablePatches();
  patches.resize(r.count(60));
  for (Patch& p : patches) {
    p.origin = r.vec3(), p.edge1 = r.vec3(), p.edge2 = r.vec3(), p.normal = r.vec3();
    p.area = r.get<float>();
    p.triangles[0] = r.get<uint32_t>(), p.triangles[1] = r.get<uint32_t>();
    p.material = r.get<uint32_t>();
    p.isQuad = r.get<uint8_t>() != 0, p.diffuse = r.get<uint8_t>() != 0;
    p.albedo = r.vec3(), p.frontExitance = r.vec3(), p.backExitance = r.vec3();
    if (p.triangles[0] >= triangles || (p.isQuad ? p.triangles[1] >= triangles : p.triangles[1] != kNoIndex))
      r.fail("is corrupt (patch triangle out of range)");
  }
  auto& elements = h.mutableElements();
  elements.resize(r.count(40));
  if (elements.size() < patches.size()) r.fail("is corrupt (fewer elements than patches)");
  for (SurfaceElement& e : elements) {
    e.o = r.vec2(), e.e1 = r.vec2(), e.e2 = r.vec2();
    e.area = r.get<float>();
    e.patch = r.get<uint32_t>(), e.parent = r.get<uint32_t>(), e.firstChild = r.get<uint32_t>();
    e.level = r.get<uint8_t>(), e.backSide = r.get<uint8_t>(), e.gradientSplit = r.get<uint8_t>();
    if (e.patch >= patches.size() || (e.parent != kNoIndex && e.parent >= elements.size()) ||
        (e.firstChild != kNoIndex && uint64_t(e.firstChild) + 4 > elements.size()))
      r.fail("is corrupt (element index out of range)");
  }
  auto& backRoots = h.mutableBackRoots();
  backRoots.resize(r.count(4));
  if (backRoots.size() != patches.size()) r.fail("is corrupt (back roots)");
  for (uint32_t& b : backRoots) {
    b = r.get<uint32_t>();
    if (b != kNoIndex && b >= elements.size()) r.fail("is corrupt (back root out of range)");
  }
  auto& clusters = h.mutableClusters();
  clusters.resize(r.count(24));
  auto& order = h.mutableClusterPatchOrder();
  for (Cluster& c : clusters) {
    c.firstPatch = r.get<uint32_t>(), c.patchCount = r.get<uint32_t>(), c.parent = r.get<uint32_t>();
    c.firstChild = r.get<uint32_t>(), c.area = r.get<float>(), c.albedoLuminance = r.get<float>();
    if ((c.parent != kNoIndex && c.parent >= clusters.size()) ||
        (c.firstChild != kNoIndex && uint64_t(c.firstChild) + 2 > clusters.size()))
      r.fail("is corrupt (cluster index out of range)");
  }
  order.resize(r.count(4));
  for (uint32_t& p : order) {
    p = r.get<uint32_t>();
    if (p >= patches.size()) r.fail("is corrupt (cluster member out of range)");
  }
  for (const Cluster& c : clusters)
    if (uint64_t(c.firstPatch) + c.patchCount > order.size()) r.fail("is corrupt (cluster range)");
  s.radiosity.resize(elements.size());
  s.irradiance.resize(elements.size());
  for (size_t i = 0; i < elements.size(); ++i) s.radiosity[i] = r.vec3(), s.irradiance[i] = r.vec3();
  auto& links = s.links.mutableAll();
  links.resize(r.count(25));
  for (Link& l : links) {
    l.receiver.bits = r.get<uint32_t>(), l.source.bits = r.get<uint32_t>();
    l.power = r.vec3();
    l.hits = r.get<uint32_t>();
    l.flags = r.get<uint8_t>();
    for (ElementId id : {l.receiver, l.source}) {
      const bool valid = (id.kind() == ElementKind::Surface && id.index() < elements.size()) ||
                         (id.kind() == ElementKind::Cluster && id.index() < clusters.size()) ||
                         id.kind() == ElementKind::Volume ||  // checked against the volume elements below
                         (id.kind() == ElementKind::Light && id.index() < 0x3fffffffu && id == l.source);
      if (!valid) r.fail("is corrupt (link element out of range)");
    }
  }
  s.unshotRadiosity.resize(r.count(12));
  if (!s.unshotRadiosity.empty() && s.unshotRadiosity.size() != elements.size()) r.fail("is corrupt (unshot radiosity)");
  for (Rgb& u : s.unshotRadiosity) u = r.vec3();
  s.statistics.absorbedInMediaPower = r.get<double>();
  readVolumes(r, s, scene);
  for (const Link& l : links)
    for (ElementId id : {l.receiver, l.source})
      if (id.kind() == ElementKind::Volume && id.index() >= s.volumes.size())
        r.fail("is corrupt (link element out of range)");
  if (!r.atEnd()) r.fail("is corrupt (trailing bytes)");
  h.rebuildTriangleMaps(scene);
  h.rebuildClusterMembership();
  s.prepareQueries();
  measureOpenVolume(scene, s);
  return s;
}

}  // namespace twopass
