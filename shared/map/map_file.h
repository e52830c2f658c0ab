// The map file: the project's own versioned binary format (docs/FORMATS.md, "Map").
//
// Byte layout, format 1.1. Everything is little-endian; floats (f32) and
// doubles (f64) are IEEE-754 bit patterns; u8/u16/u32/u64 unsigned, i32 two's
// complement; "str" is u32 length + that many bytes (UTF-8, not terminated);
// "bool" is a u8 that must be 0 or 1. Offsets are from the start of the file.
//
//   header (16 bytes)
//     0   8  magic "BIMODMAP"
//     8   2  u16 format major   (incompatible changes; a reader refuses a newer major)
//    10   2  u16 format minor   (compatible additions; a newer minor is read)
//    12   4  u32 section count
//   sections, back to back, exactly filling the bytes up to the trailer:
//     +0  4  tag, 4 ASCII bytes
//     +4  2  u16 section version
//     +6  2  u16 flags: bit 0 = required (a reader that does not know the tag
//            refuses the file; otherwise it skips the section); other bits
//            reserved, written as 0, ignored on read
//     +8  8  u64 payload length L
//    +16  L  payload
//   trailer (8 bytes)
//     "CRC3", u32 CRC-32 (zlib) of every byte before the trailer
//
// Section payloads, all version 1. Counts (n) are u32; records follow back to back.
//   ORIG (required; present only when the map is geo-registered)
//     f64 lat_deg, f64 lon_deg, f64 alt_m (ellipsoidal): the origin of the ENU map frame
//   CAMS (required, mandatory)  n, then per camera:
//     u32 camera_id, i32 width, i32 height, f64 fx, f64 fy, f64 cx, f64 cy,
//     u8 source (0 file, 1 exif, 2 default, 3 imported), u32 k, f64 distortion[k]
//   KFRM (required, mandatory)  n, then per key frame:
//     u32 frame_id, str name, u32 camera_id,
//     f64 qw, qx, qy, qz, f64 tx, ty, tz (cam_from_map),
//     bool has_geotag, and if 1: f64 lat_deg, lon_deg, alt_m, f64 accuracy_m, bool interpolated,
//     u32 k, then k keypoints of f32 x, y, scale, orientation,
//     u32 descriptor rows, u32 descriptor cols, rows*cols u8 (row-major),
//     u32 m, u64 landmark_ids[m] (UINT64_MAX = no landmark),
//     u32 s, u8 signature[s];
//     after the n key frames (in every file from format 1.1 on; absent in 1.0,
//     which is read as no errors): u32 e (0, or n), then e f64
//     registration_error, one per key frame in order: the distance from its
//     centre to the position the map was registered to, -1 = unknown
//   LMKS (required, mandatory)  n, then per landmark:
//     u64 landmark_id, f64 x, y, z (position_in_map), u8 r, g, b, f64 reprojection_error_px,
//     u32 d, u8 descriptor[d], u32 o, then o observations of u32 frame_id, u32 keypoint_index
//   BILD (optional)
//     str project_version, u32 p, then p pairs of str name, str value
//     (sorted by name), u32 i, then i inputs of str name, u64 size_bytes, u32 crc32
//
// Reading checks, in order: size >= 24 bytes, magic, format major, trailer and
// checksum, then each section with a bounds-checked reader (a count or length
// that the remaining bytes cannot hold is refused before allocating). A known
// tag with a newer section version is refused; a duplicate known section is
// refused; CAMS, KFRM and LMKS must be present; Map::Check runs last.
//
// Evolving the format: a compatible addition to a known section appends bytes
// at the end of its payload, keeps the section version and bumps the format
// minor; readers ignore payload bytes beyond what their version defines. A new
// kind of content is a new section (required if misreading the map without it
// would be wrong, optional if it is extra). Incompatible changes bump the
// section version or, for the envelope, the format major.
//
// The writer is deterministic: the same Map always gives the same bytes
// (nothing is stamped at save time), so load-then-save is byte-identical.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "shared/map/map.h"

namespace bimodal {

inline constexpr uint16_t kMapFormatMajor = 1;
inline constexpr uint16_t kMapFormatMinor = 1;      // 1.1: key frames' registration errors
inline constexpr uint16_t kMapSectionRequired = 1;  // flags bit 0

// One section as it sits in the file, before its payload is interpreted.
struct RawSection {
  std::string tag;  // exactly 4 bytes
  uint16_t version = 1;
  uint16_t flags = 0;
  std::string payload;
};

// Checks the map (errors name `path`) and writes it atomically: on any
// failure the previous file at `path` is left as it was. Throws InputError
// (invalid map) or IoError (e.g. missing folder).
void WriteMap(const std::string& path, const Map& map);
// Reads and validates a map file; throws IoError or InputError naming `path`.
Map ReadMap(const std::string& path);

// The file's bytes for `map`, after Map::Check (errors name `origin_name`).
std::string SerializeMap(const Map& map, const std::string& origin_name = "<map>");
// Parses and validates the bytes of a map file; errors name `origin_name`.
Map DeserializeMap(std::string_view bytes, const std::string& origin_name);

// The building blocks of SerializeMap, public so that tools and tests can
// make files with extra, unknown or altered sections:
// the map's sections in the order the writer puts them (no Map::Check) ...
std::vector<RawSection> SerializeSections(const Map& map);
// ... and the whole file: header, sections, checksum trailer. Throws
// std::invalid_argument for a tag that is not 4 bytes long.
std::string AssembleMapFile(uint16_t format_major, uint16_t format_minor,
                            const std::vector<RawSection>& sections);

}  // namespace bimodal
