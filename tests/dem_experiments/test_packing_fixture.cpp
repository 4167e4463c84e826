// The cached packings of the DEM-experiment tests (packing_fixture.hpp). ctest runs this
// test before the binary's other tests (FIXTURES_SETUP in CMakeLists.txt), so the packings
// are built once and every later test process loads them: the sheared one relaxes for
// several minutes, and the held-probe tests, started side by side, used to build it twice.
// Its assertions are what the other tests rely on: each packing stands at its stress, and
// a process that loads the cache gets the same state.
#include <gtest/gtest.h>

#include <stdexcept>

#include "dem/stress_path_loading.hpp"
#include "packing_fixture.hpp"

using namespace soilprobe::dem;

namespace {

// The walls' reactions are those of the last force evaluation, which a loaded state has
// not made yet: measured on a copy after one t_s.
void expect_at_stress(const Simulation& state, double p_Pa, double q_Pa, const char* what) {
  Simulation sim = state;
  sim.advance_to(sim.time() + sim.parameters().t_s());
  const soilprobe::loading::StressPoint at = wall_stress_point(sim);
  // The test criterion holds the walls to 1e-5 of their stress; 1e-3 of p leaves room.
  EXPECT_NEAR(at.p_Pa, p_Pa, 1e-3 * p_Pa) << what;
  EXPECT_NEAR(at.q_Pa, q_Pa, 1e-3 * p_Pa) << what;
}

}  // namespace

TEST(CachedPackings, StandAtTheirStresses) {
  const Simulation& iso = test::small_isotropic_packing();
  EXPECT_EQ(iso.size(), 64);
  expect_at_stress(iso, 160e3, 0.0, "isotropic 8 x 8 packing");
  const Simulation& sheared = test::small_sheared_packing();
  EXPECT_EQ(sheared.size(), 64);
  expect_at_stress(sheared, 160e3, 0.3 * 160e3, "sheared 8 x 8 packing");
  // Loaded again, as every other test process does: the same state.
  const Simulation again = test::cached_fixture("sheared8", []() -> Simulation {
    throw std::logic_error("the sheared packing was not cached");
  });
  EXPECT_EQ(again.time(), sheared.time());
  EXPECT_EQ(again.step_count(), sheared.step_count());
}
