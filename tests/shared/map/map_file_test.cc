#include "shared/map/map_file.h"

#include <algorithm>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "shared/map/binary_io.h"
#include "shared/util/error.h"
#include "shared/util/file.h"
#include "tests/helpers/expect_camera.h"
#include "tests/helpers/random.h"
#include "tests/helpers/synthetic_scene.h"
#include "tests/helpers/temp_dir.h"

namespace bimodal {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

std::vector<uint8_t> RandomBytes(Random& random, size_t size) {
  std::vector<uint8_t> bytes(size);
  for (uint8_t& byte : bytes) byte = static_cast<uint8_t>(random.NextU64());
  return bytes;
}

std::vector<MapCamera> MakeCameras(Random& random, const Camera& scene_camera) {
  MapCamera plain{7, scene_camera};
  MapCamera distorted{3, scene_camera};
  distorted.camera.width = 1280;
  distorted.camera.height = 720;
  distorted.camera.fx = random.Uniform(800.0, 1200.0);
  distorted.camera.fy = distorted.camera.fx * random.Uniform(0.99, 1.01);
  distorted.camera.cx = 639.5 + random.Normal(0.0, 3.0);
  distorted.camera.cy = 359.5 + random.Normal(0.0, 3.0);
  for (int i = 0; i < 5; ++i) distorted.camera.distortion.push_back(random.Normal(0.0, 0.05));
  distorted.camera.source = IntrinsicsSource::kExif;
  return {plain, distorted};  // not sorted by id: the order must survive
}

uint32_t FrameId(int index) { return 100 + 5 * static_cast<uint32_t>(index); }
uint64_t LandmarkId(int point) { return (uint64_t{1} << 40) + 3 * static_cast<uint64_t>(point); }

// Key frame `i` of `scene`: one keypoint per observation (appended to the
// landmark's observations) plus three matched to no landmark.
KeyFrame MakeKeyFrame(Random& random, const SyntheticScene& scene, int i, const Map& map,
                      std::vector<std::vector<Observation>>& observations) {
  KeyFrame frame;
  frame.frame_id = FrameId(i);
  frame.name = i == 1 ? "stra\u00dfe-1.jpg" : "frame-" + std::to_string(i);  // UTF-8 survives
  frame.camera_id = map.cameras[i % 2].camera_id;
  frame.cam_from_map = scene.cam_from_world[i];
  if (i % 2 == 0) {
    const Geodetic position{map.origin->lat_deg + random.Normal(0.0, 1e-4),
                            map.origin->lon_deg + random.Normal(0.0, 1e-4),
                            random.Uniform(0.0, 100.0)};
    frame.geotag = Geotag{position, random.Uniform(0.0, 10.0), i % 4 == 2};
  }
  for (const SyntheticObservation& seen : scene.observations) {
    if (seen.camera_index != i) continue;
    observations[seen.point_index].push_back(
        {frame.frame_id, static_cast<uint32_t>(frame.keypoints.size())});
    frame.keypoints.push_back({static_cast<float>(seen.pixel.x()),
                               static_cast<float>(seen.pixel.y()),
                               static_cast<float>(random.Uniform(1.0, 8.0)),
                               static_cast<float>(random.Uniform(-3.14, 3.14))});
    frame.landmark_ids.push_back(LandmarkId(seen.point_index));
  }
  for (int extra = 0; extra < 3; ++extra) {
    frame.keypoints.push_back({static_cast<float>(random.Uniform(0.0, 639.0)),
                               static_cast<float>(random.Uniform(0.0, 479.0)), 2.5f, -0.25f});
    frame.landmark_ids.push_back(kNoLandmark);
  }
  const auto rows = static_cast<Eigen::Index>(frame.keypoints.size());
  frame.descriptors.resize(rows, 128);
  const std::vector<uint8_t> bytes = RandomBytes(random, static_cast<size_t>(rows) * 128);
  std::copy(bytes.begin(), bytes.end(), frame.descriptors.data());
  if (i > 0) frame.signature = RandomBytes(random, 16 * i);
  if (i % 2 == 0) frame.registration_error = random.Uniform(0.0, 5.0);  // others unknown
  return frame;
}

// A map with every field set to something random: two cameras (one with five
// distortion coefficients), key frames with keypoints, 128-byte descriptors,
// landmark ids and signatures, some geotagged, landmarks with observations,
// an origin and build information.
Map MakeRandomMap(Random& random, int num_frames, int num_points) {
  SyntheticSceneOptions options;
  options.num_cameras = num_frames;
  options.num_points = num_points;
  options.seed = random.NextU64();
  const SyntheticScene scene = MakeSyntheticScene(options);

  Map map;
  map.origin = Geodetic{random.Uniform(-60.0, 60.0), random.Uniform(-180.0, 180.0),
                        random.Uniform(-20.0, 500.0)};
  map.cameras = MakeCameras(random, scene.camera);
  std::vector<std::vector<Observation>> observations(num_points);
  for (int i = 0; i < num_frames; ++i) {
    map.key_frames.push_back(MakeKeyFrame(random, scene, i, map, observations));
  }
  for (int j = 0; j < num_points; ++j) {
    if (observations[j].empty()) continue;
    Landmark landmark;
    landmark.landmark_id = LandmarkId(j);
    landmark.position_in_map = scene.points_in_world[j];
    landmark.rgb = {static_cast<uint8_t>(random.NextU64()), static_cast<uint8_t>(j), 255};
    landmark.reprojection_error_px = random.Uniform(0.0, 2.0);
    if (j % 5 != 0) landmark.descriptor = RandomBytes(random, 128);
    landmark.observations = observations[j];
    map.landmarks.push_back(landmark);
  }
  map.build.project_version = "0.1.0";
  map.build.parameters = {{"ba.loss", "huber"}, {"features.max_keypoints", "8000"}, {"empty", ""}};
  map.build.inputs = {{"video.mp4", 123456789012ULL, 0xdeadbeefu}, {"geotags.csv", 2048, 7}};
  return map;
}

Map MakeSmallMap(Random& random) { return MakeRandomMap(random, 2, 6); }
Map MakeLargerMap(Random& random) { return MakeRandomMap(random, 5, 80); }

void ExpectKeyFramesEqual(const KeyFrame& a, const KeyFrame& b) {
  EXPECT_EQ(a.frame_id, b.frame_id);
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.camera_id, b.camera_id);
  EXPECT_TRUE(a.cam_from_map.rotation.coeffs() == b.cam_from_map.rotation.coeffs());
  EXPECT_TRUE(a.cam_from_map.translation == b.cam_from_map.translation);
  ASSERT_EQ(a.geotag.has_value(), b.geotag.has_value());
  if (a.geotag) {
    EXPECT_EQ(a.geotag->position.lat_deg, b.geotag->position.lat_deg);
    EXPECT_EQ(a.geotag->position.lon_deg, b.geotag->position.lon_deg);
    EXPECT_EQ(a.geotag->position.alt_m, b.geotag->position.alt_m);
    EXPECT_EQ(a.geotag->accuracy_m, b.geotag->accuracy_m);
    EXPECT_EQ(a.geotag->interpolated, b.geotag->interpolated);
  }
  ASSERT_EQ(a.keypoints.size(), b.keypoints.size());
  for (size_t k = 0; k < a.keypoints.size(); ++k) {
    EXPECT_EQ(a.keypoints[k].x, b.keypoints[k].x);
    EXPECT_EQ(a.keypoints[k].y, b.keypoints[k].y);
    EXPECT_EQ(a.keypoints[k].scale, b.keypoints[k].scale);
    EXPECT_EQ(a.keypoints[k].orientation, b.keypoints[k].orientation);
  }
  ASSERT_EQ(a.descriptors.rows(), b.descriptors.rows());
  ASSERT_EQ(a.descriptors.cols(), b.descriptors.cols());
  EXPECT_TRUE(a.descriptors == b.descriptors);
  EXPECT_EQ(a.landmark_ids, b.landmark_ids);
  EXPECT_EQ(a.signature, b.signature);
  EXPECT_EQ(a.registration_error, b.registration_error);
}

void ExpectLandmarksEqual(const Landmark& a, const Landmark& b) {
  EXPECT_EQ(a.landmark_id, b.landmark_id);
  EXPECT_TRUE(a.position_in_map == b.position_in_map);
  EXPECT_EQ(a.rgb, b.rgb);
  EXPECT_EQ(a.reprojection_error_px, b.reprojection_error_px);
  EXPECT_EQ(a.descriptor, b.descriptor);
  ASSERT_EQ(a.observations.size(), b.observations.size());
  for (size_t k = 0; k < a.observations.size(); ++k) {
    EXPECT_EQ(a.observations[k].frame_id, b.observations[k].frame_id);
    EXPECT_EQ(a.observations[k].keypoint_index, b.observations[k].keypoint_index);
  }
}

// Field by field and bit-exact: the file stores IEEE bits.
void ExpectMapsEqual(const Map& a, const Map& b) {
  ASSERT_EQ(a.origin.has_value(), b.origin.has_value());
  if (a.origin) {
    EXPECT_EQ(a.origin->lat_deg, b.origin->lat_deg);
    EXPECT_EQ(a.origin->lon_deg, b.origin->lon_deg);
    EXPECT_EQ(a.origin->alt_m, b.origin->alt_m);
  }
  ASSERT_EQ(a.cameras.size(), b.cameras.size());
  for (size_t i = 0; i < a.cameras.size(); ++i) {
    EXPECT_EQ(a.cameras[i].camera_id, b.cameras[i].camera_id);
    testing::ExpectSameIntrinsics(b.cameras[i].camera, a.cameras[i].camera);
    EXPECT_EQ(a.cameras[i].camera.source, b.cameras[i].camera.source);
  }
  ASSERT_EQ(a.key_frames.size(), b.key_frames.size());
  for (size_t i = 0; i < a.key_frames.size(); ++i) {
    SCOPED_TRACE("key frame " + std::to_string(i));
    ExpectKeyFramesEqual(a.key_frames[i], b.key_frames[i]);
  }
  ASSERT_EQ(a.landmarks.size(), b.landmarks.size());
  for (size_t i = 0; i < a.landmarks.size(); ++i) {
    SCOPED_TRACE("landmark " + std::to_string(i));
    ExpectLandmarksEqual(a.landmarks[i], b.landmarks[i]);
  }
  EXPECT_EQ(a.build.project_version, b.build.project_version);
  EXPECT_EQ(a.build.parameters, b.build.parameters);
  ASSERT_EQ(a.build.inputs.size(), b.build.inputs.size());
  for (size_t i = 0; i < a.build.inputs.size(); ++i) {
    EXPECT_EQ(a.build.inputs[i].name, b.build.inputs[i].name);
    EXPECT_EQ(a.build.inputs[i].size_bytes, b.build.inputs[i].size_bytes);
    EXPECT_EQ(a.build.inputs[i].crc32, b.build.inputs[i].crc32);
  }
}

// Runs `load` and returns the InputError it throws (failing the test if none).
template <typename Load>
InputError ExpectInputError(Load load) {
  try {
    load();
  } catch (const InputError& error) {
    return error;
  }
  ADD_FAILURE() << "expected an InputError";
  return InputError("", 0, "", "");
}

std::string Assemble(const std::vector<RawSection>& sections) {
  return AssembleMapFile(kMapFormatMajor, kMapFormatMinor, sections);
}

RawSection& SectionWithTag(std::vector<RawSection>& sections, const std::string& tag) {
  for (RawSection& section : sections) {
    if (section.tag == tag) return section;
  }
  throw std::runtime_error("no section " + tag);
}

void PutU32(std::string& bytes, size_t offset, uint32_t value) {
  for (int i = 0; i < 4; ++i) bytes[offset + i] = static_cast<char>((value >> (8 * i)) & 0xff);
}

// Tests that patch an assembled file must re-seal it, or the checksum would
// catch the patch before the code under test sees it.
void ResealChecksum(std::string& bytes) {
  PutU32(bytes, bytes.size() - 4, Crc32(std::string_view(bytes).substr(0, bytes.size() - 8)));
}

TEST(MapFileTest, RoundTripPreservesEveryField) {
  Random random = testing::TestRandom();
  const Map map = MakeLargerMap(random);
  ASSERT_GE(map.landmarks.size(), 20u);
  const Map loaded = DeserializeMap(SerializeMap(map), "memory");
  ExpectMapsEqual(map, loaded);
}

TEST(MapFileTest, SaveLoadSaveIsByteIdentical) {
  Random random = testing::TestRandom();
  testing::TempDir dir;
  const Map map = MakeLargerMap(random);
  WriteMap(dir.File("first.map"), map);
  const Map loaded = ReadMap(dir.File("first.map"));
  ExpectMapsEqual(map, loaded);
  WriteMap(dir.File("second.map"), loaded);
  EXPECT_EQ(ReadFileToString(dir.File("first.map")), ReadFileToString(dir.File("second.map")));
}

// ReadMap decodes the file through a buffer of a megabyte: a map whose
// key frame descriptors (1.5 MB) and landmarks section span several refills
// reads back whole, and the streamed writer writes what SerializeMap does.
TEST(MapFileTest, AMapLargerThanTheReadBufferRoundTripsThroughAFile) {
  Random random = testing::TestRandom();
  testing::TempDir dir;
  Map map = MakeRandomMap(random, 6, 3000);
  KeyFrame& frame = map.key_frames[1];
  const size_t extra = 12000;
  const auto rows = static_cast<Eigen::Index>(frame.keypoints.size() + extra);
  frame.keypoints.resize(static_cast<size_t>(rows), Keypoint{1.0f, 2.0f, 3.0f, 0.5f});
  frame.landmark_ids.resize(static_cast<size_t>(rows), kNoLandmark);
  DescriptorMatrix descriptors(rows, 128);
  const std::vector<uint8_t> bytes = RandomBytes(random, static_cast<size_t>(rows) * 128);
  std::copy(bytes.begin(), bytes.end(), descriptors.data());
  frame.descriptors = descriptors;
  const std::string serialized = SerializeMap(map);
  ASSERT_GT(serialized.size(), size_t{3} << 20);

  WriteMap(dir.File("large.map"), map);
  EXPECT_EQ(ReadFileToString(dir.File("large.map")), serialized);
  const Map loaded = ReadMap(dir.File("large.map"));
  ExpectMapsEqual(map, loaded);
}

// The outcome of ReadMap on a file and of DeserializeMap on its bytes, as
// text: the error's field and message, or the re-serialized map.
std::string Outcome(const std::function<Map()>& load) {
  try {
    return "ok " + std::to_string(Crc32(SerializeMap(load())));
  } catch (const InputError& error) {
    return error.file() + " | " + error.field() + " | " + error.message();
  }
}

// Reading a file and decoding its bytes share every check: over truncations,
// flipped bytes and corrupt payloads with a valid checksum, both give the
// same error (file, field with offset, message) or the same map.
TEST(MapFileTest, ReadingAFileAgreesWithDecodingItsBytes) {
  Random random = testing::TestRandom();
  testing::TempDir dir;
  const std::string path = dir.File("case.map");
  const Map map = MakeSmallMap(random);
  const std::string bytes = SerializeMap(map);
  std::vector<std::string> cases;
  for (size_t length = 0; length < bytes.size(); length += 7)
    cases.push_back(bytes.substr(0, length));
  for (size_t i = 0; i < bytes.size(); i += 5) {
    cases.push_back(bytes);
    cases.back()[i] = static_cast<char>(cases.back()[i] ^ 0xff);
  }
  const std::vector<RawSection> sections = SerializeSections(map);
  for (size_t s = 0; s < sections.size(); ++s) {
    for (size_t i = 0; i < sections[s].payload.size(); i += 3) {
      std::vector<RawSection> corrupt = sections;
      corrupt[s].payload[i] = static_cast<char>(corrupt[s].payload[i] ^ 0xff);
      cases.push_back(Assemble(corrupt));
    }
  }
  std::vector<RawSection> extra = sections;
  extra.insert(extra.begin() + 2, RawSection{"XTRA", 1, 0, std::string(100, 'x')});
  cases.push_back(Assemble(extra));  // an unknown optional section is skipped unread
  cases.push_back(bytes);
  int refused = 0;
  for (size_t i = 0; i < cases.size(); ++i) {
    testing::WriteTextFile(path, cases[i]);
    const std::string from_file = Outcome([&] { return ReadMap(path); });
    EXPECT_EQ(from_file, Outcome([&] { return DeserializeMap(cases[i], path); })) << "case " << i;
    refused += from_file.rfind("ok ", 0) == 0 ? 0 : 1;
  }
  EXPECT_GT(refused, static_cast<int>(cases.size()) / 2);
  EXPECT_LT(refused, static_cast<int>(cases.size()));
}

TEST(MapFileTest, SerializationIsDeterministic) {
  Random first = testing::TestRandom();
  Random second = testing::TestRandom();
  const std::string bytes = SerializeMap(MakeLargerMap(first));
  EXPECT_EQ(bytes, SerializeMap(MakeLargerMap(second)));
  EXPECT_EQ(bytes, SerializeMap(DeserializeMap(bytes, "memory")));
}

TEST(MapFileTest, HeaderSectionsAndTrailerFollowTheDocumentedLayout) {
  Map map;
  map.origin = Geodetic{1.0, 2.0, 3.0};
  const std::string bytes = SerializeMap(map);
  const std::string header("BIMODMAP\x01\x00\x01\x00\x05\x00\x00\x00", 16);  // format 1.1
  EXPECT_EQ(bytes.substr(0, 16), header);
  // ORIG v1, required, 24-byte payload; 1.0 as IEEE-754 little-endian.
  EXPECT_EQ(bytes.substr(16, 16), std::string("ORIG\x01\x00\x01\x00\x18\0\0\0\0\0\0\0", 16));
  EXPECT_EQ(bytes.substr(32, 8), std::string("\0\0\0\0\0\0\xf0\x3f", 8));
  // An empty CAMS: count 0.
  EXPECT_EQ(bytes.substr(56, 20),
            std::string("CAMS\x01\x00\x01\x00\x04\0\0\0\0\0\0\0\0\0\0\0", 20));
  // An empty KFRM: count 0, then (format 1.1) no registration errors, 0.
  EXPECT_EQ(bytes.substr(76, 24),
            std::string("KFRM\x01\x00\x01\x00\x08\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0", 24));
  EXPECT_EQ(bytes.substr(bytes.size() - 8, 4), "CRC3");
  const std::vector<RawSection> sections = SerializeSections(map);
  ASSERT_EQ(sections.size(), 5u);
  for (const RawSection& section : sections) {
    EXPECT_EQ(section.version, 1);
    EXPECT_EQ(section.flags, section.tag == "BILD" ? 0 : kMapSectionRequired) << section.tag;
  }
}

TEST(MapFileTest, EveryFlippedByteOfASmallMapIsDetected) {
  Random random = testing::TestRandom();
  std::string bytes = SerializeMap(MakeSmallMap(random));
  int undetected = 0;
  for (size_t i = 0; i < bytes.size(); ++i) {
    bytes[i] = static_cast<char>(bytes[i] ^ 0xff);
    try {
      DeserializeMap(bytes, "flipped");
      if (++undetected <= 5) ADD_FAILURE() << "flip at offset " << i << " not detected";
    } catch (const InputError&) {
    }
    bytes[i] = static_cast<char>(bytes[i] ^ 0xff);
  }
  EXPECT_EQ(undetected, 0) << "of " << bytes.size() << " bytes";
  EXPECT_NO_THROW(DeserializeMap(bytes, "restored"));
}

TEST(MapFileTest, StridedSingleBitFlipsOfALargerMapAreDetected) {
  Random random = testing::TestRandom();
  std::string bytes = SerializeMap(MakeLargerMap(random));
  std::vector<size_t> positions;
  for (size_t i = 0; i < 64; ++i) positions.push_back(i);                           // header, ORIG
  for (size_t i = bytes.size() - 8; i < bytes.size(); ++i) positions.push_back(i);  // trailer
  for (size_t i = 0; i < bytes.size(); i += 61) positions.push_back(i);
  for (const size_t i : positions) {
    const auto bit = static_cast<char>(1 << (i % 8));
    bytes[i] = static_cast<char>(bytes[i] ^ bit);
    EXPECT_THROW(DeserializeMap(bytes, "flipped"), InputError) << "offset " << i;
    bytes[i] = static_cast<char>(bytes[i] ^ bit);
  }
}

// Past the checksum (re-sealed), corrupt payloads must still be refused
// cleanly, or accepted as a valid map: never a crash or a huge allocation.
TEST(MapFileTest, CorruptPayloadsWithValidChecksumFailCleanly) {
  Random random = testing::TestRandom();
  const std::vector<RawSection> original = SerializeSections(MakeSmallMap(random));
  int refused = 0;
  for (size_t s = 0; s < original.size(); ++s) {
    for (size_t i = 0; i < original[s].payload.size(); ++i) {
      std::vector<RawSection> sections = original;
      sections[s].payload[i] = static_cast<char>(sections[s].payload[i] ^ 0xff);
      try {
        DeserializeMap(Assemble(sections), "corrupt");
      } catch (const InputError&) {
        ++refused;
      }
    }
  }
  EXPECT_GT(refused, 0);
}

TEST(MapFileTest, TruncationAtAnyLengthIsRefused) {
  Random random = testing::TestRandom();
  const std::string bytes = SerializeMap(MakeSmallMap(random));
  for (size_t length = 0; length < bytes.size(); ++length) {
    EXPECT_THROW(DeserializeMap(std::string_view(bytes).substr(0, length), "cut"), InputError)
        << "length " << length;
  }
}

TEST(MapFileTest, TruncatedSectionNamesSectionAndOffset) {
  Random random = testing::TestRandom();
  std::vector<RawSection> sections = SerializeSections(MakeSmallMap(random));
  std::string& payload = SectionWithTag(sections, "LMKS").payload;
  payload.resize(payload.size() - 3);
  const InputError error = ExpectInputError([&] { DeserializeMap(Assemble(sections), "cut"); });
  EXPECT_THAT(error.field(), HasSubstr("section LMKS v1 @ offset "));
  EXPECT_THAT(error.field(), HasSubstr("landmarks["));
  EXPECT_THAT(error.message(), HasSubstr("truncated"));
  EXPECT_EQ(error.file(), "cut");
  EXPECT_EQ(error.line(), 0);
}

TEST(MapFileTest, GarbageCountsAndLengthsAreRefusedWithoutAllocating) {
  Random random = testing::TestRandom();
  const Map map = MakeSmallMap(random);
  std::vector<RawSection> sections = SerializeSections(map);
  PutU32(SectionWithTag(sections, "KFRM").payload, 0, 0xffffffffu);  // key frame count
  EXPECT_THAT(ExpectInputError([&] { DeserializeMap(Assemble(sections), "m"); }).field(),
              HasSubstr("section KFRM v1 @ offset"));

  // Descriptor rows of the first key frame: 0x40000000 x 128 = 128 GiB.
  sections = SerializeSections(map);
  std::string& frames = SectionWithTag(sections, "KFRM").payload;
  // count, frame_id, name, camera_id, pose, geotag, keypoints, then rows.
  const size_t rows_offset = 4 + 4 + 4 + map.key_frames[0].name.size() + 4 + 56 + 1 + 8 * 4 + 1 +
                             4 + 16 * map.key_frames[0].keypoints.size();
  ASSERT_TRUE(map.key_frames[0].geotag.has_value());
  PutU32(frames, rows_offset, 0x40000000u);
  EXPECT_THAT(ExpectInputError([&] { DeserializeMap(Assemble(sections), "m"); }).field(),
              HasSubstr("key_frames[0].descriptors"));

  // A section length of 1 TiB.
  std::string bytes = Assemble(SerializeSections(map));
  bytes[16 + 8 + 5] = '\x01';  // ORIG length, byte 5: 2^40
  ResealChecksum(bytes);
  EXPECT_THAT(ExpectInputError([&] { DeserializeMap(bytes, "m"); }).message(),
              HasSubstr("truncated"));
}

TEST(MapFileTest, WrongMagicIsRefused) {
  Random random = testing::TestRandom();
  std::string bytes = SerializeMap(MakeSmallMap(random));
  bytes.replace(0, 8, "NOTAMAP!");
  const InputError error = ExpectInputError([&] { DeserializeMap(bytes, "photo.jpg"); });
  EXPECT_THAT(error.message(), HasSubstr("not a map file (wrong magic)"));
  EXPECT_EQ(error.file(), "photo.jpg");
}

TEST(MapFileTest, TooShortFileIsRefused) {
  EXPECT_THAT(ExpectInputError([] { DeserializeMap("BIMODMAP", "short"); }).message(),
              HasSubstr("too short"));
}

TEST(MapFileTest, UnknownOptionalSectionIsSkipped) {
  Random random = testing::TestRandom();
  const Map map = MakeSmallMap(random);
  std::vector<RawSection> sections = SerializeSections(map);
  sections.insert(sections.begin() + 2, RawSection{"XTRA", 3, 0, "future content"});
  sections.push_back(RawSection{"ZZZZ", 1, 0x8000, ""});  // reserved flag bits are ignored
  const Map loaded = DeserializeMap(Assemble(sections), "newer.map");
  ExpectMapsEqual(map, loaded);
  EXPECT_EQ(SerializeMap(loaded), SerializeMap(map));
}

TEST(MapFileTest, UnknownRequiredSectionIsRefused) {
  Random random = testing::TestRandom();
  std::vector<RawSection> sections = SerializeSections(MakeSmallMap(random));
  sections.push_back(RawSection{"XTRA", 1, kMapSectionRequired, "must understand"});
  const InputError error = ExpectInputError([&] { DeserializeMap(Assemble(sections), "m"); });
  EXPECT_THAT(error.message(), HasSubstr("unknown required section 'XTRA'"));
}

TEST(MapFileTest, NewerFormatMajorIsRefusedWithBothVersions) {
  Random random = testing::TestRandom();
  const std::vector<RawSection> sections = SerializeSections(MakeSmallMap(random));
  const std::string bytes = AssembleMapFile(kMapFormatMajor + 1, 4, sections);
  const InputError error = ExpectInputError([&] { DeserializeMap(bytes, "m"); });
  EXPECT_THAT(error.message(), HasSubstr("format version 2.4 is newer than this program "
                                         "supports (1.1)"));
  EXPECT_THAT(
      ExpectInputError([&] { DeserializeMap(AssembleMapFile(0, 9, sections), "m"); }).message(),
      HasSubstr("0.9 is not supported"));
}

TEST(MapFileTest, NewerFormatMinorIsAccepted) {
  Random random = testing::TestRandom();
  const Map map = MakeSmallMap(random);
  const std::string bytes =
      AssembleMapFile(kMapFormatMajor, kMapFormatMinor + 7, SerializeSections(map));
  ExpectMapsEqual(map, DeserializeMap(bytes, "m"));
}

TEST(MapFileTest, NewerVersionOfAKnownSectionIsRefused) {
  Random random = testing::TestRandom();
  for (const char* tag : {"ORIG", "CAMS", "KFRM", "LMKS", "BILD"}) {
    std::vector<RawSection> sections = SerializeSections(MakeSmallMap(random));
    SectionWithTag(sections, tag).version = 2;
    const InputError error = ExpectInputError([&] { DeserializeMap(Assemble(sections), "m"); });
    EXPECT_THAT(error.message(), HasSubstr(std::string("section ") + tag + " version 2"));
  }
}

TEST(MapFileTest, TrailingBytesInAKnownSectionAreIgnored) {
  Random random = testing::TestRandom();
  const Map map = MakeSmallMap(random);
  std::vector<RawSection> sections = SerializeSections(map);
  for (RawSection& section : sections) section.payload += "added by format 1.2";
  ExpectMapsEqual(map, DeserializeMap(AssembleMapFile(1, 2, sections), "m"));
}

// A format 1.0 file: its key frame section ends with the last key frame.
TEST(MapFileTest, Format10MapReadsWithoutRegistrationErrors) {
  Random random = testing::TestRandom();
  Map map = MakeSmallMap(random);
  for (KeyFrame& frame : map.key_frames) frame.registration_error.reset();
  std::vector<RawSection> sections = SerializeSections(map);
  std::string& payload = SectionWithTag(sections, "KFRM").payload;
  ASSERT_EQ(payload.substr(payload.size() - 4), std::string(4, '\0'));  // no errors: count 0
  payload.resize(payload.size() - 4);
  ExpectMapsEqual(map, DeserializeMap(AssembleMapFile(1, 0, sections), "m"));
}

TEST(MapFileTest, RegistrationErrorsAreAllOrNoneAndDistances) {
  Random random = testing::TestRandom();
  const Map map = MakeSmallMap(random);  // two key frames, the first with an error
  ASSERT_EQ(map.key_frames.size(), 2u);
  ASSERT_TRUE(map.key_frames[0].registration_error.has_value());
  ASSERT_FALSE(map.key_frames[1].registration_error.has_value());
  std::vector<RawSection> sections = SerializeSections(map);
  const std::string& payload = SectionWithTag(sections, "KFRM").payload;
  // The tail: u32 2, f64 error, f64 -1.
  const size_t count_at = payload.size() - 4 - 2 * 8;

  std::vector<RawSection> one = sections;
  std::string& cut = SectionWithTag(one, "KFRM").payload;
  cut.resize(cut.size() - 8);
  PutU32(cut, count_at, 1);
  InputError error = ExpectInputError([&] { DeserializeMap(Assemble(one), "m"); });
  EXPECT_THAT(error.field(), HasSubstr("registration_errors"));
  EXPECT_THAT(error.message(), HasSubstr("1 registration errors for 2 key frames"));

  std::vector<RawSection> negative = sections;
  std::string& bytes = SectionWithTag(negative, "KFRM").payload;
  ByteWriter minus_two;
  minus_two.F64(-2.0);
  bytes.replace(count_at + 4, 8, minus_two.Release());
  error = ExpectInputError([&] { DeserializeMap(Assemble(negative), "m"); });
  EXPECT_THAT(error.field(), HasSubstr("registration_errors[0].registration_error"));
  EXPECT_THAT(error.message(), HasSubstr("not a distance"));
}

TEST(MapFileTest, DuplicateKnownSectionIsRefused) {
  Random random = testing::TestRandom();
  std::vector<RawSection> sections = SerializeSections(MakeSmallMap(random));
  sections.push_back(SectionWithTag(sections, "CAMS"));
  EXPECT_THAT(ExpectInputError([&] { DeserializeMap(Assemble(sections), "m"); }).message(),
              HasSubstr("duplicate section CAMS"));
}

TEST(MapFileTest, MissingMandatorySectionIsRefused) {
  Random random = testing::TestRandom();
  const Map map = MakeSmallMap(random);
  for (const char* tag : {"CAMS", "KFRM", "LMKS"}) {
    std::vector<RawSection> sections = SerializeSections(map);
    sections.erase(std::remove_if(sections.begin(), sections.end(),
                                  [&](const RawSection& s) { return s.tag == tag; }),
                   sections.end());
    EXPECT_THAT(ExpectInputError([&] { DeserializeMap(Assemble(sections), "m"); }).message(),
                HasSubstr(std::string("mandatory section ") + tag + " is missing"));
  }
}

TEST(MapFileTest, BytesAfterTheLastSectionAreRefused) {
  Random random = testing::TestRandom();
  std::string bytes = SerializeMap(MakeSmallMap(random));
  PutU32(bytes, 12, 4);  // one section fewer than the file holds
  ResealChecksum(bytes);
  EXPECT_THAT(ExpectInputError([&] { DeserializeMap(bytes, "m"); }).message(),
              HasSubstr("after the last section"));
}

TEST(MapFileTest, InvalidMapIsRefusedOnLoadByMapCheck) {
  Random random = testing::TestRandom();
  Map map = MakeSmallMap(random);
  map.key_frames[1].camera_id = 12345;
  const InputError error =
      ExpectInputError([&] { DeserializeMap(Assemble(SerializeSections(map)), "bad.map"); });
  EXPECT_EQ(error.field(), "key_frames[1].camera_id");
  EXPECT_EQ(error.file(), "bad.map");
}

TEST(MapFileTest, FailedSaveKeepsThePreviousFile) {
  Random random = testing::TestRandom();
  testing::TempDir dir;
  const std::string path = dir.File("city.map");
  const Map map = MakeSmallMap(random);
  WriteMap(path, map);
  const std::string before = ReadFileToString(path);
  Map broken = MakeLargerMap(random);
  broken.landmarks[0].observations[0].frame_id = 99999;  // a frame the map lacks
  const InputError error = ExpectInputError([&] { WriteMap(path, broken); });
  EXPECT_EQ(error.file(), path);
  EXPECT_EQ(error.field(), "landmarks[0].observations[0].frame_id");
  EXPECT_EQ(ReadFileToString(path), before);
  int files = 0;
  for (const auto& entry : fs::directory_iterator(dir.path())) {
    EXPECT_EQ(entry.path().filename(), "city.map");
    ++files;
  }
  EXPECT_EQ(files, 1);
}

TEST(MapFileTest, SaveIntoMissingFolderThrowsIoErrorAndCreatesNothing) {
  Random random = testing::TestRandom();
  testing::TempDir dir;
  EXPECT_THROW(WriteMap(dir.File("missing/city.map"), MakeSmallMap(random)), IoError);
  EXPECT_FALSE(fs::exists(dir.File("missing")));
  EXPECT_TRUE(fs::is_empty(dir.path()));
}

TEST(MapFileTest, ReadingAMissingFileThrowsIoError) {
  testing::TempDir dir;
  EXPECT_THROW(ReadMap(dir.File("absent.map")), IoError);
}

TEST(MapFileTest, MapWithoutOriginRoundTrips) {
  Random random = testing::TestRandom();
  Map map = MakeSmallMap(random);
  map.origin.reset();
  for (KeyFrame& frame : map.key_frames) frame.geotag.reset();
  for (const RawSection& section : SerializeSections(map)) EXPECT_NE(section.tag, "ORIG");
  const Map loaded = DeserializeMap(SerializeMap(map), "m");
  EXPECT_FALSE(loaded.origin.has_value());
  ExpectMapsEqual(map, loaded);
}

TEST(MapFileTest, EmptyMapRoundTrips) {
  const Map map;
  const std::string bytes = SerializeMap(map);
  ExpectMapsEqual(map, DeserializeMap(bytes, "m"));
  EXPECT_EQ(SerializeMap(DeserializeMap(bytes, "m")), bytes);
}

TEST(MapFileTest, AssemblyRefusesMalformedTags) {
  EXPECT_THROW(AssembleMapFile(1, 0, {RawSection{"TOOLONG", 1, 0, ""}}), std::invalid_argument);
}

}  // namespace
}  // namespace bimodal
