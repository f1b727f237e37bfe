#pragma once
// The former bounded solve (before its floating-point refinement), the baseline of the bounded-solve benchmarks;
// see legacy_box_least_squares.cpp.
#include "vine/servo/bounded_least_squares.hpp"

namespace vine::servo::legacy {

BoxLeastSquaresResult solveBoxLeastSquares(const BoxLeastSquaresProblem& problem,
                                           const ActiveSet* warm_start = nullptr);

}  // namespace vine::servo::legacy
