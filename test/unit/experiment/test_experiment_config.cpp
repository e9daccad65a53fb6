#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/experiment/experiment_config.hpp"
#include "erfinv_stage/experiment/experiment_images.hpp"

using namespace erfinv_stage;

namespace {
std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no exception)";
}
}  // namespace

TEST(ExperimentConfig, ParsesLists) {
  EXPECT_EQ(parse_number_list("--x", "25, 50,100"), (std::vector<double>{25, 50, 100}));
  EXPECT_EQ(parse_number_list("--x", "0,1e-3"), (std::vector<double>{0, 0.001}));
  EXPECT_EQ(parse_name_list("--p", "linear, erfinv"),
            (std::vector<std::string>{"linear", "erfinv"}));
}

TEST(ExperimentConfig, BadListsNameTheOptionAndItem) {
  EXPECT_NE(message_of([] { parse_number_list("--entry-speeds", "25,abc"); }).find("--entry-speeds: 'abc' is not a number"), std::string::npos);
  EXPECT_NE(message_of([] { parse_number_list("--gammas", "2,,3"); }).find("item 2"), std::string::npos);
  EXPECT_NE(message_of([] { parse_number_list("--gammas", "2,"); }).find("is empty"), std::string::npos);
  EXPECT_NE(message_of([] { parse_number_list("--sigmas", ""); }).find("the list is empty"), std::string::npos);
  EXPECT_THROW(parse_number_list("--sigmas", "1e999"), std::invalid_argument);
  EXPECT_THROW(parse_number_list("--sigmas", "nan"), std::invalid_argument);
  EXPECT_THROW(parse_number_list("--sigmas", "3mm"), std::invalid_argument);
  EXPECT_NE(message_of([] { parse_name_list("--profiles", "erfinv,erfinv"); }).find("listed twice"), std::string::npos);
}

TEST(ExperimentConfig, PaperTables) {
  const ExperimentConfig c;  // the paper's sweeps
  const auto rows = table_configurations(c);
  ASSERT_EQ(rows.size(), 3u + 3u + 5u);
  EXPECT_EQ(rows[0].table, "II");
  EXPECT_EQ(rows[0].entry_speed, 25);
  EXPECT_EQ(rows[0].gamma, 3);
  EXPECT_EQ(rows[0].sigma, 0.002);
  EXPECT_EQ(rows[4].table, "III");
  EXPECT_EQ(rows[4].gamma, 3);
  EXPECT_EQ(rows[4].entry_speed, 50);
  EXPECT_EQ(rows[10].table, "IV");
  EXPECT_EQ(rows[10].sigma, 0.05);
  EXPECT_EQ(rows[10].entry_speed, 50);
  ExperimentConfig only_iv;
  only_iv.tables = {"IV"};
  EXPECT_EQ(table_configurations(only_iv).size(), 5u);
  EXPECT_NO_THROW(validate(c));
}

TEST(ExperimentConfig, ValidateRejectsBadValues) {
  auto bad = [](auto change) {
    ExperimentConfig c;
    change(c);
    return message_of([&] { validate(c); });
  };
  EXPECT_NE(bad([](ExperimentConfig& c) { c.profiles = {"linear", "spiral"}; }).find("unknown name 'spiral'"), std::string::npos);
  EXPECT_NE(bad([](ExperimentConfig& c) { c.boundaries = {"periodic"}; }).find("'periodic'"), std::string::npos);
  EXPECT_NE(bad([](ExperimentConfig& c) { c.tables = {"V"}; }).find("'V'"), std::string::npos);
  EXPECT_NE(bad([](ExperimentConfig& c) { c.iterations = 0; }).find("iterations"), std::string::npos);
  EXPECT_NE(bad([](ExperimentConfig& c) { c.entry_speeds = {25, -5}; }).find("entry speed = -5"), std::string::npos);
  EXPECT_NE(bad([](ExperimentConfig& c) { c.sigmas = {}; }).find("empty"), std::string::npos);
  EXPECT_NE(bad([](ExperimentConfig& c) { c.lambda = -1; }).find("lambda"), std::string::npos);
  EXPECT_NE(bad([](ExperimentConfig& c) { c.px_per_mm = 0; }).find("px_per_mm"), std::string::npos);
}

TEST(ExperimentImages, Inputs) {
  const std::string dir = std::string(ERFINV_TEST_DATA_DIR) + "/experiment";
  const auto paths = collect_image_paths({dir});
  ASSERT_EQ(paths.size(), 4u);  // the PNGs, not make_images.py
  EXPECT_NE(paths[0].find("leaves_0.png"), std::string::npos);
  const LatentImage im = load_latent_image(paths[1], cv::Size(32, 16));
  EXPECT_EQ(im.image.size(), cv::Size(32, 16));
  EXPECT_EQ(im.image.type(), CV_32FC1);
  EXPECT_EQ(load_latent_image(paths[1], cv::Size(), cv::Size(20, 30)).image.size(), cv::Size(20, 30));
  EXPECT_NE(message_of([&] { load_latent_image(paths[1], cv::Size(65, 64)); }).find("smaller than the crop"), std::string::npos);
  EXPECT_NE(message_of([&] { collect_image_paths({dir + "/missing.png"}); }).find("does not exist"), std::string::npos);
  EXPECT_THROW(collect_image_paths({}), std::runtime_error);
  EXPECT_EQ(parse_size("--crop", "256x128"), cv::Size(256, 128));
  EXPECT_THROW(parse_size("--crop", "256"), std::invalid_argument);
  EXPECT_THROW(parse_size("--crop", "0x5"), std::invalid_argument);
  EXPECT_THROW(parse_size("--crop", "ax5"), std::invalid_argument);
}
