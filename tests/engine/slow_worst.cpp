// 10⁴ random scenarios at μ_cert(Lur'e) never falsify the spec (the certificate is a bound for
// every ‖w‖∞ ≤ 1, the random scenarios are such w), on the SMIB (Δt 0.5 s, z̄ = 1, full uk
// horizon) and ieee9 (Δt 5 ms, 60 s horizon).
#include <gtest/gtest.h>

#include "nadir/engine/problem.hpp"
#include "nadir/engine/worst.hpp"

namespace nadir::engine {
namespace {

TEST(SlowWorst, TenThousandRandomScenariosNeverFalsifyTheCertificate) {
  struct Case {
    const char* kase;
    double horizon;
    double zbar;
  };
  for (const Case& c : {Case{"smib", 0.0, 1.0}, Case{"ieee9", 60.0, 0.0}}) {
    ProblemOptions o;
    o.case_name = c.kase;
    o.horizon = c.horizon;
    if (c.zbar > 0) o.zbar = c.zbar;
    o.scenarios = 10000;
    o.seed = 2024;
    const Problem pb = make_problem(o);
    const CertificateSummary cert = certify(pb, CertificateOptions{});
    ASSERT_EQ(cert.status, CertificateStatus::kOk);
    ASSERT_GT(cert.mu, 0.0);
    const auto checker = pb.make_checker();
    std::vector<sim::LaneJob> jobs;
    for (long i = 0; i < pb.Q; ++i) jobs.push_back({i, cert.mu});
    std::vector<CheckResult> res(jobs.size());
    checker->check(jobs, res);
    long bad = 0;
    for (const auto& r : res) bad += !r.feasible;
    EXPECT_EQ(bad, 0) << c.kase << " at μ_cert = " << cert.mu;
  }
}

}  // namespace
}  // namespace nadir::engine
