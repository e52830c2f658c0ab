#include "shared/map/map_file.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <iterator>
#include <memory>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "shared/map/binary_io.h"
#include "shared/util/error.h"
#include "shared/util/file.h"
#include "shared/util/log.h"

namespace bimodal {
namespace {

constexpr std::string_view kMagic = "BIMODMAP";
constexpr double kUnknownRegistrationError = -1.0;  // a key frame's, in the file
constexpr std::string_view kTrailerTag = "CRC3";
constexpr size_t kHeaderSize = 16;
constexpr size_t kSectionHeaderSize = 16;
constexpr size_t kTrailerSize = 8;

// Smallest encodings of one record, for refusing counts that cannot fit.
constexpr size_t kMinCameraBytes = 4 + 4 + 4 + 4 * 8 + 1 + 4;
constexpr size_t kMinKeyFrameBytes = 4 + 4 + 4 + 7 * 8 + 1 + 4 + 4 + 4 + 4 + 4;
constexpr size_t kKeypointBytes = 4 * 4;
constexpr size_t kMinLandmarkBytes = 8 + 3 * 8 + 3 + 8 + 4 + 4;
constexpr size_t kObservationBytes = 4 + 4;
constexpr size_t kMinStringBytes = 4;
constexpr size_t kMinInputBytes = 4 + 8 + 4;

// ---------------------------------------------------------------- encoding

// Each section's encoder and decoder take the whole map, as SectionCodec holds them.
std::string EncodeOrigin(const Map& map) {
  const Geodetic& origin = *map.origin;
  ByteWriter out;
  out.F64(origin.lat_deg);
  out.F64(origin.lon_deg);
  out.F64(origin.alt_m);
  return out.Release();
}

std::string EncodeCameras(const Map& map) {
  const std::vector<MapCamera>& cameras = map.cameras;
  ByteWriter out;
  out.Count(cameras.size());
  for (const MapCamera& entry : cameras) {
    const Camera& camera = entry.camera;
    out.U32(entry.camera_id);
    out.I32(camera.width);
    out.I32(camera.height);
    out.F64(camera.fx);
    out.F64(camera.fy);
    out.F64(camera.cx);
    out.F64(camera.cy);
    out.U8(static_cast<uint8_t>(camera.source));
    out.Count(camera.distortion.size());
    for (const double coefficient : camera.distortion) out.F64(coefficient);
  }
  return out.Release();
}

void EncodeKeyFrame(const KeyFrame& frame, ByteWriter& out) {
  out.U32(frame.frame_id);
  out.String(frame.name);
  out.U32(frame.camera_id);
  const Eigen::Quaterniond& rotation = frame.cam_from_map.rotation;
  for (const double value : {rotation.w(), rotation.x(), rotation.y(), rotation.z()}) {
    out.F64(value);
  }
  for (int i = 0; i < 3; ++i) out.F64(frame.cam_from_map.translation[i]);
  out.Bool(frame.geotag.has_value());
  if (frame.geotag) {
    out.F64(frame.geotag->position.lat_deg);
    out.F64(frame.geotag->position.lon_deg);
    out.F64(frame.geotag->position.alt_m);
    out.F64(frame.geotag->accuracy_m);
    out.Bool(frame.geotag->interpolated);
  }
  out.Count(frame.keypoints.size());
  for (const Keypoint& keypoint : frame.keypoints) {
    out.F32(keypoint.x);
    out.F32(keypoint.y);
    out.F32(keypoint.scale);
    out.F32(keypoint.orientation);
  }
  out.Count(static_cast<size_t>(frame.descriptors.rows()));
  out.Count(static_cast<size_t>(frame.descriptors.cols()));
  out.Bytes(frame.descriptors.data(), static_cast<size_t>(frame.descriptors.size()));
  out.Count(frame.landmark_ids.size());
  for (const uint64_t id : frame.landmark_ids) out.U64(id);
  out.Count(frame.signature.size());
  out.Bytes(frame.signature.data(), frame.signature.size());
}

std::string EncodeKeyFrames(const Map& map) {
  const std::vector<KeyFrame>& frames = map.key_frames;
  ByteWriter out;
  out.Count(frames.size());
  for (const KeyFrame& frame : frames) EncodeKeyFrame(frame, out);
  // Format 1.1: the registration errors, all or none.
  const bool any = std::any_of(frames.begin(), frames.end(), [](const KeyFrame& frame) {
    return frame.registration_error.has_value();
  });
  out.Count(any ? frames.size() : 0);
  if (any) {
    for (const KeyFrame& frame : frames) {
      out.F64(frame.registration_error.value_or(kUnknownRegistrationError));
    }
  }
  return out.Release();
}

std::string EncodeLandmarks(const Map& map) {
  const std::vector<Landmark>& landmarks = map.landmarks;
  ByteWriter out;
  out.Count(landmarks.size());
  for (const Landmark& landmark : landmarks) {
    out.U64(landmark.landmark_id);
    for (int i = 0; i < 3; ++i) out.F64(landmark.position_in_map[i]);
    for (const uint8_t channel : landmark.rgb) out.U8(channel);
    out.F64(landmark.reprojection_error_px);
    out.Count(landmark.descriptor.size());
    out.Bytes(landmark.descriptor.data(), landmark.descriptor.size());
    out.Count(landmark.observations.size());
    for (const Observation& observation : landmark.observations) {
      out.U32(observation.frame_id);
      out.U32(observation.keypoint_index);
    }
  }
  return out.Release();
}

std::string EncodeBuildInfo(const Map& map) {
  const BuildInfo& build = map.build;
  ByteWriter out;
  out.String(build.project_version);
  out.Count(build.parameters.size());
  for (const auto& [name, value] : build.parameters) {  // std::map: sorted, deterministic
    out.String(name);
    out.String(value);
  }
  out.Count(build.inputs.size());
  for (const InputRecord& input : build.inputs) {
    out.String(input.name);
    out.U64(input.size_bytes);
    out.U32(input.crc32);
  }
  return out.Release();
}

// ---------------------------------------------------------------- decoding

void DecodeOrigin(ByteReader& in, Map& map) {
  Geodetic origin;
  origin.lat_deg = in.F64("lat_deg");
  origin.lon_deg = in.F64("lon_deg");
  origin.alt_m = in.F64("alt_m");
  map.origin = origin;
}

void DecodeCameras(ByteReader& in, Map& map) {
  const uint32_t count = in.Count("cameras", kMinCameraBytes);
  map.cameras.resize(count);
  for (uint32_t i = 0; i < count; ++i) {
    in.SetRecord("cameras", i);
    MapCamera& entry = map.cameras[i];
    Camera& camera = entry.camera;
    entry.camera_id = in.U32("camera_id");
    camera.width = in.I32("width");
    camera.height = in.I32("height");
    camera.fx = in.F64("fx");
    camera.fy = in.F64("fy");
    camera.cx = in.F64("cx");
    camera.cy = in.F64("cy");
    const uint8_t source = in.U8("source");
    if (source > static_cast<uint8_t>(IntrinsicsSource::kImported)) {
      in.Fail("source", "unknown intrinsics source " + std::to_string(source));
    }
    camera.source = static_cast<IntrinsicsSource>(source);
    camera.distortion.resize(in.Count("distortion", 8));
    for (double& coefficient : camera.distortion) coefficient = in.F64("distortion");
  }
  in.ClearRecord();
}

Rigid3d DecodePose(ByteReader& in) {
  const double qw = in.F64("cam_from_map.qw");
  const double qx = in.F64("cam_from_map.qx");
  const double qy = in.F64("cam_from_map.qy");
  const double qz = in.F64("cam_from_map.qz");
  Eigen::Vector3d translation;
  translation.x() = in.F64("cam_from_map.tx");
  translation.y() = in.F64("cam_from_map.ty");
  translation.z() = in.F64("cam_from_map.tz");
  return {Eigen::Quaterniond(qw, qx, qy, qz), translation};
}

Geotag DecodeGeotag(ByteReader& in) {
  Geotag geotag;
  geotag.position.lat_deg = in.F64("geotag.lat_deg");
  geotag.position.lon_deg = in.F64("geotag.lon_deg");
  geotag.position.alt_m = in.F64("geotag.alt_m");
  geotag.accuracy_m = in.F64("geotag.accuracy_m");
  geotag.interpolated = in.Bool("geotag.interpolated");
  return geotag;
}

DescriptorMatrix DecodeDescriptors(ByteReader& in) {
  const uint32_t rows = in.U32("descriptors.rows");
  const uint32_t cols = in.U32("descriptors.cols");
  // Bytes() checks the size against the payload before anything is allocated.
  const std::string_view data = in.Bytes(static_cast<uint64_t>(rows) * cols, "descriptors");
  DescriptorMatrix descriptors(static_cast<Eigen::Index>(rows), static_cast<Eigen::Index>(cols));
  if (!data.empty()) std::memcpy(descriptors.data(), data.data(), data.size());
  return descriptors;
}

std::vector<uint8_t> DecodeByteVector(ByteReader& in, const char* field) {
  const std::string_view data = in.Bytes(in.U32(field), field);
  return {data.begin(), data.end()};
}

void DecodeKeyFrame(ByteReader& in, KeyFrame& frame) {
  frame.frame_id = in.U32("frame_id");
  frame.name = in.String("name");
  frame.camera_id = in.U32("camera_id");
  frame.cam_from_map = DecodePose(in);
  if (in.Bool("has_geotag")) frame.geotag = DecodeGeotag(in);
  frame.keypoints.resize(in.Count("keypoints", kKeypointBytes));
  for (Keypoint& keypoint : frame.keypoints) {
    keypoint.x = in.F32("keypoints.x");
    keypoint.y = in.F32("keypoints.y");
    keypoint.scale = in.F32("keypoints.scale");
    keypoint.orientation = in.F32("keypoints.orientation");
  }
  frame.descriptors = DecodeDescriptors(in);
  frame.landmark_ids.resize(in.Count("landmark_ids", 8));
  for (uint64_t& id : frame.landmark_ids) id = in.U64("landmark_ids");
  frame.signature = DecodeByteVector(in, "signature");
}

void DecodeKeyFrames(ByteReader& in, Map& map) {
  const uint32_t count = in.Count("key_frames", kMinKeyFrameBytes);
  map.key_frames.resize(count);
  for (uint32_t i = 0; i < count; ++i) {
    in.SetRecord("key_frames", i);
    DecodeKeyFrame(in, map.key_frames[i]);
  }
  in.ClearRecord();
  if (in.remaining() == 0) return;  // format 1.0: no registration errors
  const uint32_t errors = in.Count("registration_errors", 8);
  if (errors != 0 && errors != count) {
    in.Fail("registration_errors", std::to_string(errors) + " registration errors for " +
                                       std::to_string(count) + " key frames (0 or one each)");
  }
  for (uint32_t i = 0; i < errors; ++i) {
    in.SetRecord("registration_errors", i);
    const double error = in.F64("registration_error");
    if (error == kUnknownRegistrationError) continue;
    if (!std::isfinite(error) || error < 0.0) {
      in.Fail("registration_error", "not a distance >= 0 nor -1 (unknown)");
    }
    map.key_frames[i].registration_error = error;
  }
  in.ClearRecord();
}

void DecodeLandmarks(ByteReader& in, Map& map) {
  const uint32_t count = in.Count("landmarks", kMinLandmarkBytes);
  map.landmarks.resize(count);
  for (uint32_t i = 0; i < count; ++i) {
    in.SetRecord("landmarks", i);
    Landmark& landmark = map.landmarks[i];
    landmark.landmark_id = in.U64("landmark_id");
    landmark.position_in_map.x() = in.F64("position_in_map.x");
    landmark.position_in_map.y() = in.F64("position_in_map.y");
    landmark.position_in_map.z() = in.F64("position_in_map.z");
    for (uint8_t& channel : landmark.rgb) channel = in.U8("rgb");
    landmark.reprojection_error_px = in.F64("reprojection_error_px");
    landmark.descriptor = DecodeByteVector(in, "descriptor");
    landmark.observations.resize(in.Count("observations", kObservationBytes));
    for (Observation& observation : landmark.observations) {
      observation.frame_id = in.U32("observations.frame_id");
      observation.keypoint_index = in.U32("observations.keypoint_index");
    }
  }
  in.ClearRecord();
}

void DecodeBuildInfo(ByteReader& in, Map& map) {
  BuildInfo& build = map.build;
  build.project_version = in.String("project_version");
  const uint32_t num_parameters = in.Count("parameters", 2 * kMinStringBytes);
  for (uint32_t i = 0; i < num_parameters; ++i) {
    in.SetRecord("parameters", i);
    std::string name = in.String("name");
    std::string value = in.String("value");
    if (!build.parameters.emplace(std::move(name), std::move(value)).second) {
      in.Fail("name", "duplicate parameter name");
    }
  }
  in.ClearRecord();
  build.inputs.resize(in.Count("inputs", kMinInputBytes));
  for (size_t i = 0; i < build.inputs.size(); ++i) {
    in.SetRecord("inputs", i);
    build.inputs[i].name = in.String("name");
    build.inputs[i].size_bytes = in.U64("size_bytes");
    build.inputs[i].crc32 = in.U32("crc32");
  }
  in.ClearRecord();
}

// ---------------------------------------------------------------- sections

bool HasOrigin(const Map& map) { return map.origin.has_value(); }

struct SectionCodec {
  std::string_view tag;
  uint16_t version;  // the newest version this program reads and writes
  uint16_t flags;    // as written
  bool mandatory;    // a map file without it is refused
  void (*decode)(ByteReader&, Map&);
  std::string (*encode)(const Map&);
  bool (*present)(const Map&);  // whether the writer puts it in (null: always)
};

// In the order the writer puts them.
constexpr SectionCodec kCodecs[] = {
    {"ORIG", 1, kMapSectionRequired, false, DecodeOrigin, EncodeOrigin, HasOrigin},
    {"CAMS", 1, kMapSectionRequired, true, DecodeCameras, EncodeCameras, nullptr},
    {"KFRM", 1, kMapSectionRequired, true, DecodeKeyFrames, EncodeKeyFrames, nullptr},
    {"LMKS", 1, kMapSectionRequired, true, DecodeLandmarks, EncodeLandmarks, nullptr},
    {"BILD", 1, 0, false, DecodeBuildInfo, EncodeBuildInfo, nullptr},
};
constexpr size_t kNumCodecs = std::size(kCodecs);

// The codecs of the sections the writer puts in a file for `map`.
std::vector<const SectionCodec*> SectionsOf(const Map& map) {
  std::vector<const SectionCodec*> codecs;
  for (const SectionCodec& codec : kCodecs) {
    if (codec.present == nullptr || codec.present(map)) codecs.push_back(&codec);
  }
  return codecs;
}

RawSection EncodeSection(const SectionCodec& codec, const Map& map) {
  return {std::string(codec.tag), codec.version, codec.flags, codec.encode(map)};
}

// Writes a map file to a stream as its sections come, one at a time, so
// that no more than one section's bytes are held: the header (with the
// section count given up front), each section, then the checksum trailer.
class MapFileWriter {
 public:
  MapFileWriter(std::ostream& out, uint16_t format_major, uint16_t format_minor,
                size_t section_count)
      : out_(out) {
    ByteWriter header;
    header.Bytes(kMagic);
    header.U16(format_major);
    header.U16(format_minor);
    header.Count(section_count);
    Put(header.bytes());
  }

  // Throws std::invalid_argument for a tag that is not 4 bytes long.
  void Section(const RawSection& section) {
    if (section.tag.size() != 4) {
      throw std::invalid_argument("map section tag '" + section.tag + "' is not 4 bytes");
    }
    ByteWriter header;
    header.Bytes(section.tag);
    header.U16(section.version);
    header.U16(section.flags);
    header.U64(section.payload.size());
    Put(header.bytes());
    Put(section.payload);
  }

  void Finish() {
    ByteWriter trailer;
    trailer.Bytes(kTrailerTag);
    trailer.U32(crc_);
    out_.write(trailer.bytes().data(), static_cast<std::streamsize>(trailer.size()));
  }

 private:
  void Put(std::string_view bytes) {
    out_.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    crc_ = Crc32(bytes, crc_);
  }

  std::ostream& out_;
  uint32_t crc_ = 0;
};

// Tags come from untrusted bytes: print them, escaping what is not printable.
std::string TagText(std::string_view tag) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string text;
  for (const char c : tag) {
    const auto byte = static_cast<unsigned char>(c);
    if (byte >= 0x20 && byte < 0x7f) {
      text.push_back(c);
    } else {
      text += "\\x";
      text.push_back(kHex[byte >> 4]);
      text.push_back(kHex[byte & 0xf]);
    }
  }
  return text;
}

std::string VersionText(uint16_t major, uint16_t minor) {
  return std::to_string(major) + "." + std::to_string(minor);
}

void ReadFileHeader(ByteReader& file) {
  if (file.Bytes(kMagic.size(), "magic") != kMagic) {
    file.Fail("magic", "not a map file (wrong magic)");
  }
  const uint64_t major_offset = file.offset();
  const uint16_t major = file.U16("format_major");
  const uint16_t minor = file.U16("format_minor");
  if (major > kMapFormatMajor) {
    file.FailAt(major_offset, "format_major",
                "format version " + VersionText(major, minor) +
                    " is newer than this program supports (" +
                    VersionText(kMapFormatMajor, kMapFormatMinor) + ")");
  }
  if (major < kMapFormatMajor) {
    file.FailAt(major_offset, "format_major",
                "format version " + VersionText(major, minor) +
                    " is not supported (this program reads " + std::to_string(kMapFormatMajor) +
                    ".x)");
  }
}

void VerifyTrailer(const std::shared_ptr<ByteSource>& source, const std::string& origin_name) {
  const uint64_t body_size = source->size() - kTrailerSize;
  ByteReader trailer(source, body_size, kTrailerSize, origin_name, "trailer");
  if (trailer.Bytes(kTrailerTag.size(), "tag") != kTrailerTag) {
    trailer.Fail("tag", "no checksum trailer: file truncated or corrupt");
  }
  const uint32_t stored = trailer.U32("crc32");
  if (stored != source->Crc32(0, body_size)) {
    trailer.Fail("crc32", "checksum mismatch: file is corrupt");
  }
}

// A section header as read; its payload is `payload`, not read yet.
struct SectionHeader {
  uint64_t offset = 0;  // where the tag starts
  std::string tag;
  uint16_t version = 0;
  uint16_t flags = 0;
};

void DecodeSection(ByteReader& file, const SectionHeader& section, ByteReader& payload,
                   const std::string& origin_name, bool* seen, Map& map) {
  const std::string_view tag = section.tag;
  const uint16_t version = section.version;
  size_t index = 0;
  while (index < kNumCodecs && kCodecs[index].tag != tag) ++index;
  if (index == kNumCodecs) {
    if ((section.flags & kMapSectionRequired) != 0) {
      file.FailAt(section.offset, "tag",
                  "unknown required section '" + TagText(tag) + "' v" + std::to_string(version) +
                      ": the map needs a newer program");
    }
    LogWarning() << origin_name << ": skipping unknown optional section '" << TagText(tag) << "' v"
                 << version << " (" << payload.remaining() << " bytes)";
    return;
  }
  const SectionCodec& codec = kCodecs[index];
  const uint64_t version_offset = section.offset + 4;
  if (version > codec.version) {
    file.FailAt(version_offset, "version",
                "section " + TagText(tag) + " version " + std::to_string(version) +
                    " is newer than this program supports (" + std::to_string(codec.version) + ")");
  }
  if (version == 0) file.FailAt(version_offset, "version", "section version 0 is invalid");
  if (seen[index]) file.FailAt(section.offset, "tag", "duplicate section " + TagText(tag));
  seen[index] = true;
  codec.decode(payload, map);
  // Bytes left in the payload are additions of a newer minor: ignored.
}

Map DecodeSections(ByteReader& file, const std::string& origin_name) {
  const uint32_t count = file.Count("section_count", kSectionHeaderSize);
  bool seen[kNumCodecs] = {};
  Map map;
  for (uint32_t i = 0; i < count; ++i) {
    file.SetRecord("sections", i);
    SectionHeader section;
    section.offset = file.offset();
    section.tag = std::string(file.Bytes(4, "tag"));
    section.version = file.U16("version");
    section.flags = file.U16("flags");
    const uint64_t length = file.U64("length");
    ByteReader payload =
        file.Window(length, "payload",
                    "section " + TagText(section.tag) + " v" + std::to_string(section.version));
    DecodeSection(file, section, payload, origin_name, seen, map);
  }
  file.ClearRecord();
  if (file.remaining() != 0) {
    file.FailAt(file.offset(), "sections",
                std::to_string(file.remaining()) + " bytes after the last section");
  }
  for (size_t i = 0; i < kNumCodecs; ++i) {
    if (kCodecs[i].mandatory && !seen[i]) {
      throw InputError(origin_name, 0, "sections",
                       "mandatory section " + std::string(kCodecs[i].tag) + " is missing");
    }
  }
  return map;
}

// Every check of DeserializeMap and ReadMap, in the order map_file.h gives,
// on the bytes of `source`.
Map DecodeMapFile(const std::shared_ptr<ByteSource>& source, const std::string& origin_name) {
  const uint64_t size = source->size();
  if (size < kHeaderSize + kTrailerSize) {
    throw InputError(origin_name, 0, "file size",
                     "too short for a map file (" + std::to_string(size) + " bytes, at least " +
                         std::to_string(kHeaderSize + kTrailerSize) + ")");
  }
  ByteReader file(source, 0, size - kTrailerSize, origin_name, "header");
  ReadFileHeader(file);
  VerifyTrailer(source, origin_name);
  Map map = DecodeSections(file, origin_name);
  map.Check(origin_name);
  return map;
}

}  // namespace

std::vector<RawSection> SerializeSections(const Map& map) {
  std::vector<RawSection> sections;
  for (const SectionCodec* codec : SectionsOf(map)) sections.push_back(EncodeSection(*codec, map));
  return sections;
}

std::string AssembleMapFile(uint16_t format_major, uint16_t format_minor,
                            const std::vector<RawSection>& sections) {
  std::ostringstream out;
  MapFileWriter writer(out, format_major, format_minor, sections.size());
  for (const RawSection& section : sections) writer.Section(section);
  writer.Finish();
  return std::move(out).str();
}

std::string SerializeMap(const Map& map, const std::string& origin_name) {
  map.Check(origin_name);
  return AssembleMapFile(kMapFormatMajor, kMapFormatMinor, SerializeSections(map));
}

Map DeserializeMap(std::string_view bytes, const std::string& origin_name) {
  return DecodeMapFile(std::make_shared<MemoryByteSource>(bytes), origin_name);
}

void WriteMap(const std::string& path, const Map& map) {
  map.Check(path);
  WriteStreamAtomically(path, [&map](std::ostream& out) {
    const std::vector<const SectionCodec*> codecs = SectionsOf(map);
    MapFileWriter writer(out, kMapFormatMajor, kMapFormatMinor, codecs.size());
    for (const SectionCodec* codec : codecs) writer.Section(EncodeSection(*codec, map));
    writer.Finish();
  });
}

Map ReadMap(const std::string& path) {
  return DecodeMapFile(std::make_shared<FileByteSource>(path), path);
}

}  // namespace bimodal
