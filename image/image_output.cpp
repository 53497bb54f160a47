#include "image/image_output.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>
#include <functional>
#include <memory>
#include <set>
#include <stdexcept>
#include <system_error>
#include <thread>

#include "core/error.h"

namespace twopass {
namespace {

namespace fs = std::filesystem;

constexpr const char* kMetadataPrefix = "twopass:";

std::string lowercaseExtension(const fs::path& path) {
  std::string extension = path.extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return char(std::tolower(c)); });
  return extension;
}

bool isBeautyChannel(const std::string& channel) {
  return channel == "R" || channel == "G" || channel == "B" || channel == "A";
}

// The EXR channel name of one channel of a layer (see writeImage in the header).
std::string fileChannelName(const ImageLayer& layer, const std::string& channel) {
  if (layer.name.empty()) return channel;
  if (layer.channels.size() == 1 && channel == layer.name) return channel;
  return layer.name + "." + channel;
}

// A malformed RenderedImage is a bug in the renderer, not bad user input.
void checkImageShape(const RenderedImage& image) {
  if (image.width <= 0 || image.height <= 0)
    throw std::invalid_argument("writeImage: empty image " + std::to_string(image.width) + " x " +
                                std::to_string(image.height));
  const std::size_t pixelCount = std::size_t(image.width) * std::size_t(image.height);
  std::set<std::string> fileNames;
  for (const ImageLayer& layer : image.layers) {
    if (layer.channels.empty()) throw std::invalid_argument("writeImage: layer '" + layer.name + "' has no channels");
    if (layer.pixels.size() != pixelCount * layer.channels.size())
      throw std::invalid_argument("writeImage: layer '" + layer.name + "' holds " +
                                  std::to_string(layer.pixels.size()) + " values, expected " +
                                  std::to_string(pixelCount * layer.channels.size()));
    for (const std::string& channel : layer.channels) {
      if (channel.empty() || channel.find('.') != std::string::npos)
        throw std::invalid_argument("writeImage: layer '" + layer.name + "' has channel name '" + channel +
                                    "' (must be non-empty, without '.')");
      // A bare channel that is not R/G/B/A would read back as its own layer.
      if (layer.name.empty() && !isBeautyChannel(channel))
        throw std::invalid_argument("writeImage: beauty channel '" + channel + "' is not R, G, B or A");
      if (!layer.name.empty() && isBeautyChannel(fileChannelName(layer, channel)))
        throw std::invalid_argument("writeImage: layer '" + layer.name + "' would read back as the beauty");
      if (!fileNames.insert(fileChannelName(layer, channel)).second)
        throw std::invalid_argument("writeImage: channel '" + fileChannelName(layer, channel) + "' appears twice");
    }
  }
}

// The start of the name of every temporary sibling of `path`: ".<stem>.tmp-".
std::string temporaryPrefix(const fs::path& path) {
  // Appended piece by piece: `"." + std::string` trips a GCC 12 -Wrestrict false positive.
  std::string name = ".";
  name += path.stem().string();
  name += ".tmp-";
  return name;
}

// Hidden, unique within this machine, same extension (OIIO chooses the writer by it).
fs::path temporarySibling(const fs::path& path) {
  const auto ticks = std::chrono::steady_clock::now().time_since_epoch().count();
  const std::size_t thread = std::hash<std::thread::id>{}(std::this_thread::get_id());
  std::string name = temporaryPrefix(path);
  name += std::to_string(getpid()) + "-" + std::to_string(thread % 100000) + "-" + std::to_string(ticks % 1000000000);
  name += path.extension().string();
  return path.parent_path() / name;
}

// Writes `bytes` to a new file `target`, forces them to disk and renames it over `output`,
// checking every call: OIIO's PNG writer does not notice a failed write (a full disk would
// leave a truncated PNG), so images are encoded in memory and the file I/O happens here.
// The temporary is flock-ed from its creation to its rename, so that removeTemporarySiblings
// in another process (a rerun, a farm's overlapping task) leaves it alone; the kernel drops
// the lock however this process ends. Messages name `output`, the file the user asked for.
void writeDurablyAndRename(const fs::path& target, const std::vector<unsigned char>& bytes, const fs::path& output) {
  const int descriptor = ::open(target.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (descriptor < 0)
    throw SystemError("cannot write '" + output.string() + "' (creating '" + target.string() +
                      "'): " + std::system_category().message(errno));
  ::flock(descriptor, LOCK_EX | LOCK_NB);  // a filesystem without locks: the age rule alone protects it
  int error = 0;
  for (std::size_t written = 0; written < bytes.size() && !error;) {
    const ssize_t count = ::write(descriptor, bytes.data() + written, bytes.size() - written);
    if (count > 0)
      written += std::size_t(count);
    else if (count < 0 && errno != EINTR)
      error = errno;
    else if (count == 0)
      error = EIO;
  }
  if (!error && ::fsync(descriptor) != 0) error = errno;
  std::string failure = error ? "cannot write '" + output.string() + "': " + std::system_category().message(error) : "";
  // Atomic on POSIX: readers see the old or the new file.
  if (!error && ::rename(target.c_str(), output.c_str()) != 0) {
    error = errno;
    failure = "cannot move '" + target.string() + "' to '" + output.string() + "': " +
              std::system_category().message(error);
  }
  if (error) ::unlink(target.c_str());  // ours: created above with O_EXCL
  ::close(descriptor);  // after the rename: the data is on disk already, and the lock held to the end
  if (error) throw SystemError(failure);
}

// True when no process holds `file`'s lock (its writer is gone) and it has not been written
// for a few seconds (a writer locks its file right after creating it: this covers the moment
// between). Removes it then, holding the lock while it does.
bool removeIfAbandoned(const fs::path& file) {
  int descriptor = ::open(file.c_str(), O_RDWR | O_NOFOLLOW | O_CLOEXEC | O_NONBLOCK);
  if (descriptor < 0) descriptor = ::open(file.c_str(), O_RDONLY | O_NOFOLLOW | O_CLOEXEC | O_NONBLOCK);
  if (descriptor < 0) return false;
  const bool held = ::flock(descriptor, LOCK_EX | LOCK_NB) != 0 && errno == EWOULDBLOCK;
  std::error_code error;
  const auto written = fs::last_write_time(file, error);
  const bool recent = error || fs::file_time_type::clock::now() - written < std::chrono::seconds(5);
  const bool removed = !held && !recent && ::unlink(file.c_str()) == 0;
  ::close(descriptor);
  return removed;
}

// The writer OIIO picks for `path`'s extension, able to encode into memory.
std::unique_ptr<OIIO::ImageOutput> createWriter(const fs::path& path) {
  std::unique_ptr<OIIO::ImageOutput> output = OIIO::ImageOutput::create(path.string());
  if (!output) throw SystemError("OpenImageIO has no writer for '" + path.string() + "': " + OIIO::geterror());
  if (!output->supports("ioproxy"))
    throw SystemError(std::string("OpenImageIO's ") + output->format_name() + " writer cannot encode into memory");
  return output;
}

// The file contents of an image: `pixels` (interleaved, of `type`) described by `spec`, in
// the format of `path`'s extension.
std::vector<unsigned char> encodeWithOiio(const fs::path& path, const OIIO::ImageSpec& spec, OIIO::TypeDesc type,
                                          const void* pixels) {
  std::unique_ptr<OIIO::ImageOutput> output = createWriter(path);
  std::vector<unsigned char> bytes;
  OIIO::Filesystem::IOVecOutput memory(bytes);
  if (!output->set_ioproxy(&memory) || !output->open(path.string(), spec))
    throw SystemError("cannot encode '" + path.string() + "': " + output->geterror());
  const bool encoded = output->write_image(type, pixels);
  const bool closed = output->close();
  if (!encoded || !closed) throw SystemError("cannot encode '" + path.string() + "': " + output->geterror());
  return bytes;
}

void addMetadata(OIIO::ImageSpec& spec, const RenderedImage& image) {
  for (const auto& [key, value] : image.metadata) spec.attribute(kMetadataPrefix + key, value);
}

// Every layer's channels, interleaved per pixel in layer order.
std::vector<unsigned char> encodeExr(const RenderedImage& image, const fs::path& path) {
  std::vector<std::string> names;
  for (const ImageLayer& layer : image.layers)
    for (const std::string& channel : layer.channels) names.push_back(fileChannelName(layer, channel));
  OIIO::ImageSpec spec(image.width, image.height, int(names.size()), OIIO::TypeDesc::FLOAT);
  spec.channelnames = names;
  spec.alpha_channel = -1;
  spec.z_channel = -1;
  for (std::size_t index = 0; index < names.size(); ++index) {
    if (names[index] == "A") spec.alpha_channel = int(index);
    if (names[index] == "Z") spec.z_channel = int(index);
  }
  spec.attribute("compression", "zip");
  addMetadata(spec, image);

  const std::size_t pixelCount = std::size_t(image.width) * std::size_t(image.height);
  std::vector<float> interleaved(pixelCount * names.size());
  std::size_t firstChannel = 0;
  for (const ImageLayer& layer : image.layers) {
    const std::size_t layerChannels = layer.channels.size();
    for (std::size_t pixel = 0; pixel < pixelCount; ++pixel)
      std::copy_n(layer.pixels.data() + pixel * layerChannels, layerChannels,
                  interleaved.data() + pixel * names.size() + firstChannel);
    firstChannel += layerChannels;
  }
  return encodeWithOiio(path, spec, OIIO::TypeDesc::FLOAT, interleaved.data());
}

std::vector<unsigned char> encodePng(const std::vector<std::uint8_t>& codes, const RenderedImage& image,
                                     const fs::path& path) {
  OIIO::ImageSpec spec(image.width, image.height, 3, OIIO::TypeDesc::UINT8);
  addMetadata(spec, image);
  return encodeWithOiio(path, spec, OIIO::TypeDesc::UINT8, codes.data());
}

// Groups EXR channels back into layers (the inverse of fileChannelName).
std::vector<ImageLayer> layersFromChannels(const std::vector<std::string>& names, const std::vector<float>& pixels,
                                           std::size_t pixelCount) {
  struct Placement {
    std::size_t layer, channelInLayer;
  };
  std::vector<ImageLayer> layers{ImageLayer{}};  // the beauty first, dropped below if empty
  std::vector<Placement> placements;
  for (const std::string& name : names) {
    std::string layerName, channel;
    if (const std::size_t dot = name.rfind('.'); dot != std::string::npos) {
      layerName = name.substr(0, dot);
      channel = name.substr(dot + 1);
    } else {
      layerName = isBeautyChannel(name) ? "" : name;
      channel = name;
    }
    auto found = std::find_if(layers.begin(), layers.end(), [&](const ImageLayer& l) { return l.name == layerName; });
    if (found == layers.end()) found = layers.insert(layers.end(), ImageLayer{layerName, {}, {}});
    found->channels.push_back(channel);
    placements.push_back({std::size_t(found - layers.begin()), found->channels.size() - 1});
  }
  for (ImageLayer& layer : layers) layer.pixels.resize(pixelCount * layer.channels.size());
  for (std::size_t pixel = 0; pixel < pixelCount; ++pixel)
    for (std::size_t index = 0; index < names.size(); ++index) {
      ImageLayer& layer = layers[placements[index].layer];
      layer.pixels[pixel * layer.channels.size() + placements[index].channelInLayer] =
          pixels[pixel * names.size() + index];
    }
  if (layers.front().channels.empty()) layers.erase(layers.begin());
  return layers;
}

// Non-EXR files: the beauty only, grey expanded to RGB.
ImageLayer beautyFromPicture(const std::vector<float>& pixels, int channelCount, std::size_t pixelCount) {
  const bool grey = channelCount <= 2;
  const bool hasAlpha = channelCount == 2 || channelCount >= 4;
  ImageLayer beauty{"", {"R", "G", "B"}, {}};
  if (hasAlpha) beauty.channels.push_back("A");
  const std::size_t stride = beauty.channels.size();
  beauty.pixels.resize(pixelCount * stride);
  for (std::size_t pixel = 0; pixel < pixelCount; ++pixel) {
    const float* source = pixels.data() + pixel * channelCount;
    float* target = beauty.pixels.data() + pixel * stride;
    for (int c = 0; c < 3; ++c) target[c] = source[grey ? 0 : c];
    if (hasAlpha) target[3] = source[grey ? 1 : 3];
  }
  return beauty;
}

// The largest image readImage decodes: the renderer writes at most 65536 a side, and a few
// dozen channels (beauty and AOV layers).
constexpr int kMaxReadSide = 65536;
constexpr int kMaxReadChannels = 1024;

// OIIO's reader for an EXR or a PNG, told by the first bytes; InputError for anything else.
// Reading only the formats twopass writes keeps OIIO from trying each of its readers (DICOM,
// FITS, ...) on a file that is neither, as ImageInput::open does when the extension's fails.
std::unique_ptr<OIIO::ImageInput> readerFor(const unsigned char* head, size_t size, const std::string& name) {
  static const unsigned char kExrMagic[4] = {0x76, 0x2f, 0x31, 0x01}, kPngMagic[4] = {0x89, 'P', 'N', 'G'};
  const char* format = size >= 4 && std::memcmp(head, kExrMagic, 4) == 0   ? "openexr"
                       : size >= 4 && std::memcmp(head, kPngMagic, 4) == 0 ? "png"
                                                                          : nullptr;
  if (!format) throw InputError("image '" + name + "' is neither an OpenEXR nor a PNG file");
  std::unique_ptr<OIIO::ImageInput> input = OIIO::ImageInput::create(format);
  if (!input) throw SystemError(std::string("OpenImageIO has no ") + format + " reader: " + OIIO::geterror());
  return input;
}

// A PNG's chunks, walked by their length fields: none may claim more bytes than the file holds.
// libpng allocates a chunk's declared length before reading it: a 710-byte file whose tEXt
// chunk claimed 1.87 GB made `twopass compare` take 1.9 GB (found by tests/fuzz/fuzz_image;
// tests/image/data/huge-chunk.png). `read(offset, out, n)` reads n bytes or returns false.
void checkPngChunks(uint64_t size, const std::function<bool(uint64_t, unsigned char*, size_t)>& read,
                    const std::string& name) {
  for (uint64_t at = 8; at + 8 <= size;) {
    unsigned char head[8];
    if (!read(at, head, 8)) return;  // OIIO says what is wrong
    const uint64_t length = uint64_t(head[0]) << 24 | uint64_t(head[1]) << 16 | uint64_t(head[2]) << 8 | head[3];
    if (length > size - at - 8 || size - at - 8 - length < 4)  // the data, then a 4-byte CRC
      throw InputError("image '" + name + "': the PNG chunk at byte " + std::to_string(at) + " claims " +
                       std::to_string(length) + " bytes, more than the file holds (" + std::to_string(size) +
                       " bytes)");
    if (std::memcmp(head + 4, "IEND", 4) == 0) return;
    at += 12 + length;
  }
}

std::unique_ptr<OIIO::ImageInput> openForReading(const fs::path& path) {
  std::error_code error;
  if (!fs::exists(path, error)) throw InputError("image '" + path.string() + "' does not exist");
  if (fs::is_directory(path, error)) throw InputError("image '" + path.string() + "' is a directory");
  unsigned char head[4] = {};
  std::ifstream in(path, std::ios::binary);
  in.read(reinterpret_cast<char*>(head), sizeof head);
  std::unique_ptr<OIIO::ImageInput> input = readerFor(head, size_t(in.gcount()), path.string());
  if (std::string(input->format_name()) == "png") {
    in.clear();
    const uint64_t size = fs::file_size(path, error);
    checkPngChunks(
        error ? 0 : size,
        [&](uint64_t offset, unsigned char* out, size_t n) {
          in.seekg(std::streamoff(offset));
          return bool(in.read(reinterpret_cast<char*>(out), std::streamsize(n)));
        },
        path.string());
  }
  OIIO::ImageSpec spec;
  if (!input->open(path.string(), spec))
    throw InputError("cannot read image '" + path.string() + "': " + input->geterror());
  return input;
}

// Every string attribute "twopass:<key>", in the file's order.
std::vector<std::pair<std::string, std::string>> metadataOf(const OIIO::ImageSpec& spec) {
  std::vector<std::pair<std::string, std::string>> metadata;
  const std::string prefix = kMetadataPrefix;
  for (const OIIO::ParamValue& attribute : spec.extra_attribs) {
    const std::string name = attribute.name().string();
    if (attribute.type() == OIIO::TypeDesc::STRING && name.rfind(prefix, 0) == 0)
      metadata.emplace_back(name.substr(prefix.size()), attribute.get_string());
  }
  return metadata;
}

}  // namespace

void validateOutputPath(const fs::path& path) {
  const std::string extension = lowercaseExtension(path);
  if (extension != ".exr" && extension != ".png")
    throw InputError("output '" + path.string() + "': unsupported format '" + path.extension().string() +
                     "' (use .exr or .png)");
  std::error_code error;
  if (fs::is_directory(path, error)) throw InputError("output '" + path.string() + "' is a directory");
  const fs::path directory = path.parent_path().empty() ? fs::path(".") : path.parent_path();
  if (!fs::exists(directory, error))
    throw InputError("output '" + path.string() + "': directory '" + directory.string() + "' does not exist");
  if (!fs::is_directory(directory, error))
    throw InputError("output '" + path.string() + "': '" + directory.string() + "' is not a directory");
  // A folder that cannot be written (permissions, a read-only filesystem) is the system's
  // refusal, not bad input: exit 2, as when writing fails later; said before any rendering.
  if (::access(directory.c_str(), W_OK | X_OK) != 0)
    throw SystemError("cannot write '" + path.string() + "': directory '" + directory.string() +
                      "' is not writable (" + std::system_category().message(errno) + ")");
  createWriter(path);  // an OIIO lacking the writer fails now, not after the render
}

size_t removeTemporarySiblings(const fs::path& path) {
  const fs::path folder = path.parent_path().empty() ? fs::path(".") : path.parent_path();
  const std::string prefix = temporaryPrefix(path), extension = path.extension().string();
  std::vector<fs::path> stale;
  std::error_code error;
  for (const auto& entry : fs::directory_iterator(folder, error)) {
    const std::string name = entry.path().filename().string();
    // The prefix, then digits and dashes only (pid-thread-ticks), then the extension.
    if (name.size() <= prefix.size() + extension.size() || name.rfind(prefix, 0) != 0 ||
        name.compare(name.size() - extension.size(), extension.size(), extension) != 0)
      continue;
    const std::string middle = name.substr(prefix.size(), name.size() - prefix.size() - extension.size());
    if (middle.find_first_not_of("0123456789-") == std::string::npos) stale.push_back(entry.path());
  }
  size_t removed = 0;
  for (const fs::path& file : stale) removed += removeIfAbandoned(file) ? 1 : 0;
  return removed;
}

void writeImage(const RenderedImage& image, const fs::path& path, const DisplaySettings& display) {
  validateOutputPath(path);
  checkImageShape(image);
  const bool png = lowercaseExtension(path) == ".png";
  // Everything that can fail on bad input, and the encoding, happen before a file exists.
  const std::vector<unsigned char> bytes =
      png ? encodePng(encodeForDisplay(image, display), image, path) : encodeExr(image, path);

  writeFileAtomically(path, bytes);
}

void writeFileAtomically(const fs::path& path, const std::vector<unsigned char>& bytes) {
  writeDurablyAndRename(temporarySibling(path), bytes, path);  // removes its temporary when it fails
}

namespace {

// The pixels, layers and metadata of an opened image; `name` is the file named in messages.
RenderedImage decodeImage(OIIO::ImageInput& input, const std::string& name) {
  const OIIO::ImageSpec& spec = input.spec();
  if (spec.width <= 0 || spec.height <= 0 || spec.depth != 1 || spec.nchannels <= 0)
    throw InputError("image '" + name + "': unsupported size or channel count");
  // A header may claim anything: refuse what would not fit before allocating for it.
  const double floats = double(spec.width) * double(spec.height) * double(spec.nchannels);
  const double physical = double(sysconf(_SC_PHYS_PAGES)) * double(sysconf(_SC_PAGE_SIZE));
  if (spec.width > kMaxReadSide || spec.height > kMaxReadSide || spec.nchannels > kMaxReadChannels ||
      floats * sizeof(float) > 0.5 * physical)
    throw InputError("image '" + name + "': " + std::to_string(spec.width) + " x " + std::to_string(spec.height) +
                     " pixels of " + std::to_string(spec.nchannels) + " channels is more than this reader takes (" +
                     std::to_string(kMaxReadSide) + " a side, " + std::to_string(kMaxReadChannels) +
                     " channels, half the machine's memory)");

  const std::size_t pixelCount = std::size_t(spec.width) * std::size_t(spec.height);
  std::vector<float> pixels(pixelCount * std::size_t(spec.nchannels));
  if (!input.read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, pixels.data()))
    throw InputError("cannot read the pixels of image '" + name + "': " + input.geterror());

  RenderedImage image;
  image.width = spec.width;
  image.height = spec.height;
  if (std::string(input.format_name()) == "openexr")
    image.layers = layersFromChannels(spec.channelnames, pixels, pixelCount);
  else
    image.layers.push_back(beautyFromPicture(pixels, spec.nchannels, pixelCount));
  image.metadata = metadataOf(spec);
  input.close();
  return image;
}

}  // namespace

RenderedImage readImage(const fs::path& path) {
  std::unique_ptr<OIIO::ImageInput> input = openForReading(path);
  return decodeImage(*input, path.string());
}

RenderedImage readImageFromMemory(const unsigned char* bytes, size_t size, const std::string& name) {
  OIIO::Filesystem::IOMemReader memory(bytes, size);
  std::unique_ptr<OIIO::ImageInput> input = readerFor(bytes, size, name);
  if (std::string(input->format_name()) == "png")
    checkPngChunks(
        size,
        [&](uint64_t offset, unsigned char* out, size_t n) {
          if (offset + n > size) return false;
          std::memcpy(out, bytes + offset, n);
          return true;
        },
        name);
  OIIO::ImageSpec spec;
  if (!input->supports("ioproxy") || !input->set_ioproxy(&memory) || !input->open(name, spec))
    throw InputError("cannot read image '" + name + "': " + input->geterror());
  return decodeImage(*input, name);
}

std::vector<std::pair<std::string, std::string>> readImageMetadata(const fs::path& path) {
  std::unique_ptr<OIIO::ImageInput> input = openForReading(path);
  auto metadata = metadataOf(input->spec());
  input->close();
  return metadata;
}

}  // namespace twopass
