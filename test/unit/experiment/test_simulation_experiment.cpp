#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "erfinv_stage/experiment/experiment_report.hpp"
#include "erfinv_stage/imaging/noise_model.hpp"
#include "erfinv_stage/experiment/simulation_experiment.hpp"

using namespace erfinv_stage;

namespace {

std::vector<LatentImage> tiny_images() {
  return load_latent_images(
      collect_image_paths({std::string(ERFINV_TEST_DATA_DIR) + "/experiment"}));
}

const ConfigurationResult& row(const ExperimentResult& r, const std::string& table, double value,
                               const std::string& boundary, const std::string& region) {
  for (const auto& x : r.rows) {
    const Configuration& c = x.configuration;
    const double v = table == "II" ? c.entry_speed : table == "III" ? c.gamma : c.sigma;
    if (c.table == table && v == value && x.boundary == boundary && x.region == region) return x;
  }
  throw std::runtime_error("row not found");
}

double mean_mse(const ConfigurationResult& r, const std::string& profile) {
  for (const auto& p : r.profiles)
    if (p.profile == profile) return summarize(p.mse).mean;
  throw std::runtime_error("profile not found");
}

double mean_observed(const ConfigurationResult& r, const std::string& profile) {
  for (const auto& p : r.profiles)
    if (p.profile == profile) return summarize(p.observed_mse).mean;
  throw std::runtime_error("profile not found");
}

}  // namespace

TEST(BlurSymmetric, ConventionAndBoundary) {
  // Tap c of a 1 x 3 kernel moves light by c - 1 columns: [0 0 1] shifts by +1.
  cv::Mat impulse = cv::Mat::zeros(5, 9, CV_32F);
  impulse.at<float>(2, 4) = 1;
  const cv::Mat k = (cv::Mat_<float>(1, 3) << 0, 0, 1);
  const cv::Mat b = blur_symmetric(impulse, k);
  EXPECT_FLOAT_EQ(b.at<float>(2, 5), 1.0f);
  EXPECT_FLOAT_EQ(b.at<float>(2, 4), 0.0f);
  // A mirrored boundary keeps a constant image constant up to the edge (no dark border).
  const cv::Mat flat(8, 16, CV_32F, cv::Scalar(0.7f));
  const cv::Mat box(1, 7, CV_32F, cv::Scalar(1.0f / 7));
  double lo, hi;
  cv::minMaxLoc(blur_symmetric(flat, box), &lo, &hi);
  EXPECT_NEAR(lo, 0.7, 1e-6);
  EXPECT_NEAR(hi, 0.7, 1e-6);
  EXPECT_THROW(blur_symmetric(flat, cv::Mat(1, 3, CV_32F, cv::Scalar(0.5f))), std::exception);
}

// The pipeline relies on eq. 5's alpha field depending on the seed only, so that every profile
// of an image gets the same field (common random numbers).
TEST(SimulationExperiment, CommonRandomNumbers) {
  NoiseModel m;
  m.sigma = 0.01;
  m.lambda = 100;
  m.mode = NoiseMode::AlphaSampling;
  const cv::Mat b1(16, 16, CV_32F, cv::Scalar(0.2f)), b2(16, 16, CV_32F, cv::Scalar(0.6f));
  const cv::Mat n1 = apply_noise(b1, m, 7) - b1, n2 = apply_noise(b2, m, 7) - b2;
  const cv::Mat a1 = n1 / std::sqrt(0.2 / 100 + 1e-4), a2 = n2 / std::sqrt(0.6 / 100 + 1e-4);
  EXPECT_LT(cv::norm(a1, a2, cv::NORM_INF), 1e-4);
  EXPECT_GT(cv::norm(a1, cv::NORM_INF), 0.5);
}

TEST(SimulationExperiment, DeterministicForASeed) {
  ExperimentConfig c;
  c.tables = {"IV"};
  c.sigmas = {0.01};
  c.profiles = {"linear", "erfinv"};
  c.iterations = 5;
  c.threads = 2;
  const auto images = tiny_images();
  const ExperimentResult a = run_experiment(c, images);
  c.threads = 1;
  const ExperimentResult b = run_experiment(c, images);
  std::ostringstream ta, tb;
  print_tables(ta, a);
  print_tables(tb, b);
  EXPECT_EQ(ta.str(), tb.str());
  ASSERT_EQ(a.rows.size(), b.rows.size());
  for (std::size_t i = 0; i < a.rows.size(); ++i)
    for (std::size_t p = 0; p < a.rows[i].profiles.size(); ++p)
      EXPECT_EQ(a.rows[i].profiles[p].mse, b.rows[i].profiles[p].mse);
  c.seed = 2;  // another noise field changes the numbers
  const ExperimentResult d = run_experiment(c, images);
  EXPECT_NE(a.rows[0].profiles[0].mse, d.rows[0].profiles[0].mse);
}

// docs/MATH.md §13, checked on the tiny test set (4 dead-leaves images, 64x64), Table II.
// What this implementation shows, asserted as it is:
//  - RL with zero padding (scikit-image): linear > parabolic_rtd > erfinv over the full frame,
//    erfinv improving as v_e grows, and RL's output worse than its blurred input.
//  - RL with symmetric boundaries (consistent with the forward blur): the box PSF (linear)
//    restores better than erfinv and parabolic_rtd.
//  - The two-arc parabolic profile (speed 0 at x_eps: ~14% of the PSF in its centre pixel)
//    beats linear in both modes.
TEST(SimulationExperiment, OrderingsDependOnTheBoundary) {
  ExperimentConfig c;
  c.tables = {"II"};
  c.profiles = {"linear", "parabolic", "parabolic_rtd", "erfinv"};
  const ExperimentResult r = run_experiment(c, tiny_images());
  ASSERT_EQ(r.rows.size(), 3u * 2 * 2);
  // linear, parabolic and every erfinv/parabolic_rtd speed: 1 + 1 + 3 + 3 cases, 4 images, 2 modes.
  EXPECT_EQ(r.restorations, 8 * 4 * 2);
  double erfinv_prev = 1e9;
  for (double ve : c.entry_speeds) {
    const auto& zero = row(r, "II", ve, "zero", "full");
    EXPECT_GT(mean_mse(zero, "linear"), mean_mse(zero, "parabolic_rtd")) << ve;
    EXPECT_GT(mean_mse(zero, "parabolic_rtd"), mean_mse(zero, "erfinv")) << ve;
    EXPECT_LT(mean_mse(zero, "erfinv"), erfinv_prev) << ve;
    erfinv_prev = mean_mse(zero, "erfinv");
    EXPECT_GT(mean_mse(zero, "linear"), mean_observed(zero, "linear")) << ve;
    EXPECT_GT(mean_mse(zero, "linear"), mean_mse(zero, "parabolic")) << ve;
    for (const char* region : {"full", "interior"}) {
      const auto& sym = row(r, "II", ve, "symmetric", region);
      EXPECT_LT(mean_mse(sym, "linear"), mean_mse(sym, "erfinv")) << ve << region;
      EXPECT_LT(mean_mse(sym, "linear"), mean_mse(sym, "parabolic_rtd")) << ve << region;
      EXPECT_LT(mean_mse(sym, "parabolic"), mean_mse(sym, "linear")) << ve << region;
      EXPECT_LT(mean_mse(sym, "linear"), mean_observed(sym, "linear")) << ve << region;
    }
  }
  // Every pair of the 4 profiles is t-tested in every row, on the 4 paired images.
  for (const auto& x : r.rows) {
    ASSERT_EQ(x.tests.size(), 6u);
    EXPECT_EQ(x.tests[0].mse.n, 4u);
  }
}

TEST(SimulationExperiment, InfeasibleConfigurationsAreReportedNotThrown) {
  ExperimentConfig c;
  c.tables = {"II", "III"};
  c.entry_speeds = {10, 50};  // 2 gamma / tau = 12: erfinv needs more; dwell needs 24
  c.gammas = {3, 40};         // 2 gamma = 80 mm = 641 px > 64 px images
  c.fixed_entry_speed = 200;
  c.profiles = {"linear", "erfinv", "dwell"};
  c.boundaries = {"symmetric"};
  c.iterations = 2;
  const ExperimentResult r = run_experiment(c, tiny_images());
  const auto& slow = row(r, "II", 10, "symmetric", "full");
  EXPECT_TRUE(slow.profiles[0].feasible);
  EXPECT_EQ(slow.profiles[0].mse.size(), 4u);
  EXPECT_FALSE(slow.profiles[1].feasible);
  EXPECT_NE(slow.profiles[1].reason.find("2 gamma / tau"), std::string::npos)
      << slow.profiles[1].reason;
  EXPECT_TRUE(slow.profiles[1].mse.empty());
  EXPECT_FALSE(slow.profiles[2].feasible);
  EXPECT_NE(slow.profiles[2].reason.find("dwell"), std::string::npos) << slow.profiles[2].reason;
  EXPECT_TRUE(slow.tests.empty());  // one feasible profile: nothing to pair
  EXPECT_TRUE(row(r, "II", 50, "symmetric", "full").profiles[1].feasible);
  const auto& wide = row(r, "III", 40, "symmetric", "full");
  for (const auto& p : wide.profiles) EXPECT_FALSE(p.feasible) << p.profile;
  for (int k : {0, 1})  // dwell at gamma 40 already fails on v_e < 4 gamma / tau
    EXPECT_NE(wide.profiles[k].reason.find("kernel width"), std::string::npos)
        << wide.profiles[k].reason;

  std::ostringstream text;
  print_tables(text, r);
  EXPECT_NE(text.str().find("infeasible [1]"), std::string::npos);
  EXPECT_NE(text.str().find("[1] Inverse Error at 10 mm/s: "), std::string::npos) << text.str();
  EXPECT_NE(text.str().find("RL boundary: symmetric"), std::string::npos);
  EXPECT_NE(text.str().find("region: interior"), std::string::npos);

  const std::string csv = ::testing::TempDir() + "erfinv_experiment_test.csv";
  const std::string json = ::testing::TempDir() + "erfinv_experiment_test.json";
  write_csv(csv, r);
  write_json(json, r);
  std::ifstream fc(csv);
  std::string header, line;
  std::getline(fc, header);
  EXPECT_EQ(header.rfind("table,boundary,region,gamma_mm,entry_speed_mm_s,sigma,profile,n,"
                         "mse_mean,mse_std,", 0), 0u);
  std::getline(fc, line);
  EXPECT_EQ(line.rfind("II,symmetric,full,3,10,0.002,linear,4,", 0), 0u) << line;
  std::getline(fc, line);
  EXPECT_NE(line.find(",infeasible,"), std::string::npos) << line;
  EXPECT_NE(line.find("II,symmetric,full,3,10,0.002,erfinv,0,,,"), std::string::npos) << line;
  std::ifstream fj(json);
  const nlohmann::json j = nlohmann::json::parse(fj);
  EXPECT_EQ(j["results"].size(), r.rows.size());
  EXPECT_EQ(j["results"][0]["profiles"][1]["status"], "infeasible");
  EXPECT_TRUE(j["results"][0]["profiles"][1]["mse_mean"].is_null());
  const auto& fast = j["results"][2];  // II, v_e 50, symmetric, full
  EXPECT_EQ(fast["entry_speed_mm_s"], 50.0);
  EXPECT_EQ(fast["t_tests"].size(), 3u);
  EXPECT_TRUE(fast["t_tests"][0]["p_two_sided"].is_number());
  std::remove(csv.c_str());
  std::remove(json.c_str());
}

TEST(ExperimentReport, PaperNumberFormat) {
  EXPECT_EQ(paper_number(1.891e-2), "1.891E-2");
  EXPECT_EQ(paper_number(0.12994), "1.299E-1");
  EXPECT_EQ(paper_number(9.99996e-3), "1.000E-2");
  EXPECT_EQ(paper_number(2346.0), "2.346E3");
  EXPECT_EQ(paper_number(-2.938e-2), "-2.938E-2");
  EXPECT_EQ(profile_title("erfinv"), "Inverse Error");
}
