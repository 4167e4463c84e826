// Drift-corrected ("held") stress probes (dem/stress_probe.hpp, hold_ratio > 0): every probe
// and an unloaded reference clone run for the same fixed time, and the reference's strain
// (the creep of the sheared start state) is subtracted. On the cached 8 x 8 packing at
// (p, q) = (160, 48) kPa, which still creeps at the fast tests' relaxation criterion, the
// corrected responses behave as the paper's incremental response must: more strain in the
// loading direction than in the opposite one, and linear in the amplitude in an unloading
// direction.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "common/conventions.hpp"
#include "common/error.hpp"
#include "dem/stress_path_loading.hpp"
#include "dem/stress_probe.hpp"
#include "packing_fixture.hpp"

using namespace soilprobe::dem;
using soilprobe::kPi;

namespace {

ProbeSettings held_settings() {
  ProbeSettings s;
  s.loading.alpha4 = 400;  // a ramp of 200 t_s
  s.hold_ratio = 200;
  return s;
}

double norm(const ProbeResponse& r) { return std::hypot(r.de_walls, r.dgamma_walls); }

ProbeResponse corrected(const Simulation& start, double amplitude, double theta, const ProbeSettings& s,
                        const ProbeResponse& reference) {
  ProbeResponse r = run_probe(start, amplitude, theta, s);
  subtract_drift(r, reference);
  return r;
}

}  // namespace

TEST(HeldProbe, TheReferenceIsTheUnloadedCloneAndCorrectsItselfToZero) {
  const Simulation& start = test::small_sheared_packing();
  const ProbeSettings s = held_settings();
  const ProbeResponse ref = run_probe(start, 0.0, 0.0, s);
  // A fixed duration: ramp t0/2 and hold, whatever the state does.
  const double ts = start.parameters().t_s();
  EXPECT_NEAR(ref.cost.ramp_time_s / ts, 200.0, 0.02);
  EXPECT_NEAR(ref.cost.relax_time_s / ts, 200.0, 0.02);
  EXPECT_EQ(ref.dp_Pa, 0.0);
  std::printf("[ measured ] creep of the sheared 8 x 8 packing in 400 t_s: de %.3e, dgamma %.3e\n",
              ref.de_walls, ref.dgamma_walls);
  // The same clone again is bit-identical: corrected by itself it is exactly zero.
  ProbeResponse again = run_probe(start, 0.0, 0.0, s);
  subtract_drift(again, ref);
  EXPECT_EQ(again.de, 0.0);
  EXPECT_EQ(again.dgamma_walls, 0.0);
  EXPECT_EQ(again.de_walls_drift, ref.de_walls);
  EXPECT_EQ(again.dgamma_walls_drift, ref.dgamma_walls);
  // The record survives the campaign's JSON.
  const ProbeResponse back = ProbeResponse::from_json(again.to_json());
  EXPECT_EQ(back.dgamma_walls_drift, ref.dgamma_walls);
}

TEST(HeldProbe, LoadingDirectionRespondsMoreThanTheOppositeOne) {
  const Simulation& start = test::small_sheared_packing();
  const ProbeSettings s = held_settings();
  const ProbeResponse ref = run_probe(start, 0.0, 0.0, s);
  const double A = 2.5e-3;
  const ProbeResponse load = corrected(start, A, kPi / 4, s, ref);
  const ProbeResponse unload = corrected(start, A, 5 * kPi / 4, s, ref);
  std::printf("[ measured ] held |d eps| loading %.3e (de %.3e, dgamma %.3e), unloading %.3e (de %.3e, "
              "dgamma %.3e), creep %.3e\n",
              norm(load), load.de_walls, load.dgamma_walls, norm(unload), unload.de_walls,
              unload.dgamma_walls, std::hypot(ref.de_walls, ref.dgamma_walls));
  EXPECT_GT(norm(load), 1.5 * norm(unload));
  EXPECT_GT(load.dgamma_walls, 0.0);
  EXPECT_LT(unload.dgamma_walls, 0.0);
  // The strains are read at rest: the stress the walls hold is the springs', the dashpots
  // carry a small part of it (measured: below 1e-3 of p), whatever the hold leaves of the creep.
  const double p = demanded_stress_point(start).p_Pa;
  for (const ProbeResponse* r : {&ref, &load, &unload}) {
    std::printf("[ measured ] theta %.0f deg: the dashpots carry p %.3g, q %.3g of p\n", r->theta_deg,
                r->p_viscous_Pa / p, r->q_viscous_Pa / p);
    EXPECT_LT(std::abs(r->p_viscous_Pa), 0.01 * p);
    EXPECT_LT(std::abs(r->q_viscous_Pa), 0.01 * p);
    EXPECT_EQ(ProbeResponse::from_json(r->to_json()).q_viscous_Pa, r->q_viscous_Pa);
  }
}

TEST(HeldProbe, UnloadingResponseIsLinearInTheAmplitude) {
  const Simulation& start = test::small_sheared_packing();
  const ProbeSettings s = held_settings();
  const ProbeResponse ref = run_probe(start, 0.0, 0.0, s);
  const double A = 2.5e-3;
  const ProbeResponse a1 = corrected(start, A, 5 * kPi / 4, s, ref);
  const ProbeResponse a2 = corrected(start, 2 * A, 5 * kPi / 4, s, ref);
  const double ratio = norm(a2) / norm(a1);
  std::printf("[ measured ] held unloading probe |d eps|: A %.3e, 2A %.3e, ratio %.3f\n", norm(a1), norm(a2),
              ratio);
  EXPECT_NEAR(ratio, 2.0, 0.2);
  EXPECT_NEAR(std::atan2(a2.dgamma_walls, a2.de_walls), std::atan2(a1.dgamma_walls, a1.de_walls), 0.1);
}

// The frame criterion of the relaxation (EquilibriumCriterion::strain_rate): after a shear
// ramp the relaxation stops once the frame's strain rate is below the threshold, and the
// frame then stays put to that rate (creep decays; it does not restart).
TEST(Relaxation, TheFrameCriterionStopsWhenTheFrameHasStopped) {
  Simulation sim = test::small_isotropic_packing();
  LoadingSettings ls;
  ls.alpha4 = 400;
  ls.relaxation = experiment_equilibrium();
  ls.relaxation.strain_rate = 1e-7;
  ls.relaxation.wall_stress_tolerance = 1e-4;
  ls.relaxation.max_time_ratio = 2e4;
  const LoadingRecord rec = ramp_and_relax(sim, {160e3, 0.3 * 160e3}, ls, "shear ramp");
  ASSERT_TRUE(rec.converged);
  const double ts = sim.parameters().t_s();
  std::printf("[ measured ] frame criterion 1e-7 / t_s met after %.0f t_s of relaxation\n",
              rec.relax_time_s / ts);
  EXPECT_GE(rec.relax_time_s / ts, 49.9);  // at least one check interval
  const double w = sim.width(), h = sim.height();
  sim.advance_to(sim.time() + 100 * ts);
  const double rate = std::max(std::abs(sim.width() - w) / w, std::abs(sim.height() - h) / h) / 100;
  EXPECT_LT(rate, 3e-7);

  RelaxationCriterion bad = experiment_equilibrium();
  bad.strain_rate = -1;
  try {
    bad.validate("test");
    ADD_FAILURE() << "a negative strain rate was accepted";
  } catch (const soilprobe::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("relax-strain-rate"), std::string::npos) << e.what();
  }
}
