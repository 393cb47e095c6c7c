#pragma once
// A sequence of QPs of one size in one compact binary file (`.qps`), for the recorded closed-loop
// sequences of the benchmarks and tests (bench/data/qp_sequences/): exact doubles, G's upper triangle
// and C stored sparse, and a sparsity pattern stored only when it differs from the previous problem's
// (the controller's G and C keep their pattern from period to period), so that a few hundred QPs of
// the humanoid take a few MB instead of the `.qp` text's tens.
//
// Layout (little-endian): "FRQPSEQ1", int32 n, m, count; then per problem: uint8 flags (bit 0: G's
// pattern as the previous problem's, bit 1: C's), [uint32 nnz, nnz × (uint16 row, uint16 col)] when
// the pattern is new, nnz × float64 values, for G (upper triangle, row ≤ col) then C; then a (n), l, u
// (m), xl, xu (n) and c0 as float64 (±inf allowed in l, u, xl, xu only).
#include <string>
#include <vector>

#include "qp/qp_file.hpp"

namespace frugal::qp {

// Every problem must have the first one's n and m, n and m at most 65535, finite G, C, a, c0 without
// NaN anywhere and a symmetric G (std::invalid_argument naming the problem otherwise). Written
// atomically (temporary file + rename); std::runtime_error when it cannot be written.
void write_qp_sequence(const std::string& path, const std::vector<Problem>& problems);
// Throws ParseError "FILE: problem K: …" for a malformed file (bad magic, sizes beyond kQpMaxDim or
// kQpMaxDenseBytes, an index out of range or below the diagonal, a pattern reused before one was
// given, a non-finite value where none is allowed, truncation, trailing bytes) and
// std::runtime_error when it cannot be read. The problems are named "K" (6 digits, from 0).
std::vector<Problem> read_qp_sequence(const std::string& path);

}  // namespace frugal::qp
