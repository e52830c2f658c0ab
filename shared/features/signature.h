// Per-frame binary retrieval signatures, one code per grid cell, compared by
// Hamming distance (paper 3.1: the shot is compared with each frame by the
// Hamming distance of their features, partition by partition).
//
// SIFT descriptors are not binary, so each cell's features are first turned
// into a fixed-length bit string without any training or vocabulary (nothing
// to store beside the map, the same code for mapper and localizer):
//
//   kWords: every RootSIFT descriptor is hashed to one of 2^bits "words" by
//     the signs of `bits` fixed random projections of its offset from a
//     fixed centre (the unit vector with equal components; sign random
//     projections, Charikar 2002), so that a descriptor has the same word in
//     every frame and shot; a cell's code has bit w set when some feature of
//     the cell has word w. Two views of the same place share words wherever
//     they share features.
//   kGist: a cell's code has bit d set when the cell's mean descriptor
//     exceeds, in dimension d, the median over the frame's cells: where the
//     frame's gradient orientations concentrate (a binarised GIST).
//
// Distances: cell to same cell (the paper's partition by partition), summed.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "shared/features/grid_sift.h"

namespace bimodal {

enum class SignatureKind : uint8_t { kWords = 1, kGist = 2 };
// "words" or "gist" (as a map records it), and back; the parser throws
// ConfigError on another name.
const char* SignatureKindName(SignatureKind kind);
SignatureKind ParseSignatureKind(const std::string& name);

struct SignatureOptions {
  SignatureKind kind = SignatureKind::kWords;
  int word_bits = 10;  // kWords: 2^bits words, 2^bits / 8 bytes per cell

  void Check() const;
  int BytesPerCell() const;
};

// The signature: `cells` codes of BytesPerCell() bytes each, cell-major.
std::vector<uint8_t> ComputeSignature(const Features& features, int cells,
                                      const SignatureOptions& options);

// Sum over cells of the Hamming distance between the two codes of a cell.
// Both signatures must have the same size (else ConfigError).
int SignatureDistance(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b);

// The least SignatureDistance over the in-plane rotations of b's cell layout
// on a rows x cols grid (row-major cells): 0 and 180 degrees, and 90 and 270
// when the grid is square (the grid divides the image in proportion, so a
// rotated frame's cells are exactly a permutation of the upright one's).
// Words and gist come from SIFT descriptors, which are already rotation
// invariant, so this finds a frame taken upside down or on its side (image
// collections captured so, a camera turned in the hand) that the cell-wise
// distance misses. Throws ConfigError on mismatched sizes.
int SignatureDistanceUpToRotation(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b,
                                  int rows, int cols);

// Hamming distance between the cell-wise OR of each signature: position in
// the image ignored.
int SignatureDistanceAnyCell(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b,
                             int cells);

}  // namespace bimodal
