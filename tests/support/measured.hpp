#pragma once
// Results the docs quote, asserted against the value measured when the docs were written: the
// bound is a margin over that value (not a loose limit), so a regression fails; a result known
// to be bad is asserted both ways, so an improvement fails too and the docs get updated.
// Every check prints one line "measured: WHAT = VALUE (recorded R, bound ...)": after a change
// that moves a figure, rerun the test, copy the new values into the test and into the docs
// table that quotes it (docs/verification.md names the test next to each figure).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

namespace hpmseis::testing {

/// got <= recorded x margin + noise (an error, a misfit, a reflection: smaller is better).
inline void expect_at_most(const std::string& what, double got, double recorded,
                           double margin = 1.25, double noise = 0.0) {
  const double bound = recorded * margin + noise;
  std::printf("measured: %s = %.6g (recorded %.6g, bound <= %.6g)\n", what.c_str(), got, recorded,
              bound);
  EXPECT_LE(got, bound) << what << ": recorded " << recorded << ", now " << got
                        << " (a regression; if intended, update the test and the docs)";
}

/// |got - recorded| <= rel x |recorded| + noise: a value asserted as measured, both ways (a
/// known-bad result, or one that must not drift either way).
inline void expect_as_measured(const std::string& what, double got, double recorded,
                               double rel = 0.2, double noise = 0.0) {
  const double tol = rel * std::fabs(recorded) + noise;
  std::printf("measured: %s = %.6g (recorded %.6g, bound %.6g..%.6g)\n", what.c_str(), got,
              recorded, recorded - tol, recorded + tol);
  EXPECT_NEAR(got, recorded, tol) << what << ": recorded " << recorded << ", now " << got
                                  << " (update the test and the docs if the change is intended)";
}

}  // namespace hpmseis::testing
