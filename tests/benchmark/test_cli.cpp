// The command-line program on bad input: a clear message and exit code 2, never a crash or a hang.
#include <sys/wait.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "artvs/benchmark/sim_runner.h"
#include "artvs/core/random.h"
#include "artvs/simulation/poses.h"
#include "artvs/simulation/renderer.h"
#include "artvs/simulation/scene.h"
#include "common/run_artvs.h"
#include "common/test_support.h"

namespace {

using artvs::test::CliRun;
using artvs::test::runArtvs;

std::string tempFile(const std::string& name, const std::string& text) {
  const auto dir = std::filesystem::temp_directory_path() / "artvs_cli_test";
  std::filesystem::create_directories(dir);
  const auto p = (dir / name).string();
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

void expectError(const CliRun& r, const std::string& needle) {
  EXPECT_NE(r.code, 0) << r.output;
  EXPECT_LT(r.code, 128) << "crashed: " << r.output;
  EXPECT_NE(r.output.find(needle), std::string::npos) << "expected '" << needle << "' in: " << r.output;
}

}  // namespace

TEST(Cli, UnreadablePosterIsAClearError) {
  expectError(runArtvs("sim --method oracle --first 4 --quiet --poster /nonexistent/poster.png"),
              "/nonexistent/poster.png");
  expectError(runArtvs("sim --method oracle --first 4 --quiet --poster " + tempFile("empty.png", "")), "empty.png");
  expectError(runArtvs("sim --method oracle --first 4 --quiet --poster " + tempFile("junk.png", "not an image")),
              "junk.png");
}

TEST(Cli, ImpossibleOptionsAreRejected) {
  expectError(runArtvs("sim --method warp-drive"), "unknown method");
  expectError(runArtvs("sim --method orb --trials 10"), "multiple of 4");
  expectError(runArtvs("sim --method orb --clock fps:0"), "invalid clock");
  expectError(runArtvs("sim --method orb --shard 2/2"), "--shard");
  expectError(runArtvs("sim --method orb --stride 0"), "--stride");
  expectError(runArtvs("sim --method orb --index 500"), "outside");
  expectError(runArtvs("sim --method artvs --backbone /nonexistent/weights"), "/nonexistent/weights");
  expectError(runArtvs("sim --config " + tempFile("bad.yaml", "method: orb\ngian: 0.3\n")), "gian");
}

TEST(Cli, BadServoInputsAreClearErrors) {
  expectError(
      runArtvs("servo --desired /nonexistent.png --current /nonexistent.png --depth x.npy --intrinsics 1,1,1,1"),
      "cannot read image");
  expectError(runArtvs("report " + tempFile("bad.jsonl", "{broken\n")), "bad.jsonl:1");
}

TEST(Cli, PosesCsvHasTheDocumentedHeader) {
  const CliRun r = runArtvs("poses --trials 8");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(r.output.rfind("index,x,y,z,r00,r01,r02,r10,r11,r12,r20,r21,r22,et0_cm,er0_deg\n", 0), 0u) << r.output;
}

TEST(Cli, SimWritesOneJsonLinePerTrialAndReportSummarisesThem) {
  const auto out = (std::filesystem::temp_directory_path() / "artvs_cli_test" / "oracle.jsonl").string();
  std::filesystem::remove(out);
  const CliRun r =
      runArtvs("sim --method oracle --trials 500 --index 3 --index 7 --max-iterations 30 --quiet --out " + out);
  ASSERT_EQ(r.code, 0) << r.output;
  std::ifstream in(out);
  std::string line;
  int lines = 0;
  while (std::getline(in, line)) {
    ++lines;
    for (const char* key :
         {"\"index\"", "\"method\"", "\"perturbed\"", "\"converged\"", "\"stop_reason\"", "\"iterations\"",
          "\"et0_cm\"", "\"er0_deg\"", "\"et_cm\"", "\"er_deg\"", "\"compute_s\"", "\"poster\"", "\"clock\""})
      EXPECT_NE(line.find(key), std::string::npos) << key;
  }
  EXPECT_EQ(lines, 2);
  const CliRun rep = runArtvs("report " + out);
  ASSERT_EQ(rep.code, 0) << rep.output;
  EXPECT_NE(rep.output.find("| oracle | no | 2 |"), std::string::npos) << rep.output;
}

// The coarse fallback (issue 25) on a benchmark trial whose native 256 pass finds 2 best buddies from the first
// iteration (default poster, perturbed, trial 290): off, every iteration is skipped; on, the first one already
// runs at 512 and none is skipped. The record names the setting only when it is on.
TEST(Cli, CoarseFallbackGivesACommandWhereTheNativePassFindsNoMatches) {
  const auto dir = std::filesystem::temp_directory_path() / "artvs_cli_test";
  std::filesystem::create_directories(dir);
  auto run = [&](const std::string& extra) {
    const std::string out = (dir / "fallback.jsonl").string();
    std::filesystem::remove(out);
    const CliRun r = runArtvs(
        "sim --method artvs --backbone builtin --alignment fine --robust-control true --perturb "
        "--index 290 --max-iterations 3 --threads 1 --quiet --out " +
        out + extra);
    EXPECT_EQ(r.code, 0) << r.output;
    std::ifstream in(out);
    std::string line;
    std::getline(in, line);
    return nlohmann::json::parse(line);
  };
  const nlohmann::json off = run(" --coarse-fallback-size 0");
  EXPECT_EQ(off["skipped_iterations"], 3);
  EXPECT_FALSE(off.contains("fallback_iteration"));
  const nlohmann::json on = run(" --coarse-fallback-size 512 --coarse-fallback-after 200");
  EXPECT_EQ(on["skipped_iterations"], 0);
  EXPECT_EQ(on["fallback_iteration"], 0);
  EXPECT_EQ(on["coarse_fallback_size"], 512);
  EXPECT_EQ(on["coarse_fallback_after"], 200);
}

// Rescoring the alignment (fine-1024-rescored): on perturbed trial 55 of the default poster the best candidate is
// the right one (0 deg against a roll of -3), but its similarity fit turns it by 16 deg, past half the spacing;
// scored again at that angle it loses to the candidate's own angle.
TEST(Cli, AlignmentRescoringKeepsARightCandidateItsRefinementWouldSpoil) {
  const auto dir = std::filesystem::temp_directory_path() / "artvs_cli_test";
  std::filesystem::create_directories(dir);
  const std::string out = (dir / "rescore.jsonl").string();
  std::filesystem::remove(out);
  const CliRun r = runArtvs(
      "sim --method artvs --backbone builtin --alignment fine-1024-rescored --perturb --index 55 --max-iterations 1 "
      "--threads 1 --quiet --out " +
      out);
  ASSERT_EQ(r.code, 0) << r.output;
  std::ifstream in(out);
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  const nlohmann::json j = nlohmann::json::parse(line);
  EXPECT_EQ(j["align_rescore"], 3);
  const double truth = j["rotation_deg"].get<double>() - j["residual_roll_deg"].get<double>();
  EXPECT_LE(std::abs(j["residual_roll_deg"].get<double>()), 15.0);
  // What fine-1024 would have chosen: the best candidate's refined angle, more than half the spacing off.
  const nlohmann::json* best = nullptr;
  int rescored = 0;
  for (const nlohmann::json& c : j["align_candidates"]) {
    if (!best || c["score"].get<double>() > (*best)["score"].get<double>()) best = &c;
    if (c["refined_score"].get<double>() >= 0) ++rescored;
  }
  ASSERT_NE(best, nullptr);
  EXPECT_EQ(rescored, 3);
  EXPECT_GT(std::abs(std::remainder((*best)["refined"].get<double>() - truth, 360.0)), 15.0);
  EXPECT_LT((*best)["refined_score"].get<double>(), (*best)["score"].get<double>());
}

TEST(Cli, ResumeRunsOnlyTheTrialsTheOutputFileLacks) {
  const auto out = (std::filesystem::temp_directory_path() / "artvs_cli_test" / "resume.jsonl").string();
  std::filesystem::remove(out);
  const std::string common = "sim --method oracle --trials 500 --max-iterations 5 --out " + out;
  ASSERT_EQ(runArtvs(common + " --index 3 --quiet").code, 0);
  // Trial 3 is on record: only 7 runs. Under another label or on another poster nothing is on record: both run.
  const CliRun again = runArtvs(common + " --index 3 --index 7 --resume");
  ASSERT_EQ(again.code, 0) << again.output;
  EXPECT_NE(again.output.find("resume: 1 of 2 trials already in"), std::string::npos) << again.output;
  ASSERT_EQ(runArtvs(common + " --index 3 --index 7 --resume --label other --quiet").code, 0);
  const std::string small_solvay =
      "/usr/share/visp-images-data/ViSP-images/Solvay/Solvay_conference_1927_Version2_1280x881.png";
  ASSERT_EQ(runArtvs(common + " --index 3 --index 7 --resume --poster " + small_solvay + " --quiet").code, 0);
  std::ifstream in(out);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  ASSERT_EQ(lines.size(), 6u);
  EXPECT_NE(lines[1].find("\"index\":7"), std::string::npos) << lines[1];
  EXPECT_NE(lines[4].find("1280x881.png"), std::string::npos) << lines[4];
  expectError(runArtvs("sim --method oracle --index 3 --resume --quiet"), "--resume needs --out");
}

// --dry-run (what scripts/campaign.py checks each campaign line with) runs nothing and names the selected trials, and
// with --resume those the output file still lacks; bad lines fail as a real run would.
TEST(Cli, DryRunPrintsTheSelectedTrialsAndRunsNothing) {
  const auto out = (std::filesystem::temp_directory_path() / "artvs_cli_test" / "dry.jsonl").string();
  std::filesystem::remove(out);
  ASSERT_EQ(runArtvs("sim --method oracle --trials 500 --index 3 --max-iterations 5 --quiet --out " + out).code, 0);
  const CliRun r = runArtvs("sim --method oracle --stride 100 --shard 0/2 --out " + out + " --resume --dry-run");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("\"selected\":[0,200,400]"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("\"remaining\":[0,200,400]"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("\"shard\":[0,2]"), std::string::npos) << r.output;
  const CliRun again = runArtvs("sim --method oracle --index 3 --index 7 --out " + out + " --resume --dry-run");
  EXPECT_NE(again.output.find("\"remaining\":[7]"), std::string::npos) << again.output;
  std::ifstream in(out);
  int lines = 0;
  for (std::string line; std::getline(in, line);) ++lines;
  EXPECT_EQ(lines, 1);  // nothing ran
  expectError(runArtvs("sim --method oracle --dry-run --poster /nonexistent/poster.png"), "/nonexistent/poster.png");
  expectError(runArtvs("sim --method artvs --backbone /nonexistent/weights --dry-run"), "/nonexistent/weights");
  expectError(runArtvs("sim --method orb --bogus 1 --dry-run"), "--bogus");
}

// `render --pose-index I --perturb --seed S` shows the very view trial I of `sim --perturb --seed S` starts from.
TEST(Cli, RenderShowsTheStartViewOfAPerturbedTrial) {
  const auto png = (std::filesystem::temp_directory_path() / "artvs_cli_test" / "trial3.png").string();
  std::filesystem::create_directories(std::filesystem::path(png).parent_path());
  const CliRun r = runArtvs("render --pose-index 3 --perturb --seed 7 --out " + png);
  ASSERT_EQ(r.code, 0) << r.output;
  artvs::PosterScene scene = artvs::loadPosterScene("");
  artvs::Rng rng(artvs::perturbationSeed(7, 3));
  scene.texture = artvs::perturbTexture(scene.texture, rng, artvs::PerturbationParams{});
  const auto poses = artvs::sampleInitialPoses(artvs::PoseSamplerParams{});
  const cv::Mat expected = artvs::Renderer(scene, artvs::simulationCamera()).render(poses[3].wMc).image;
  const cv::Mat written = cv::imread(png, cv::IMREAD_UNCHANGED);
  ASSERT_EQ(written.size(), expected.size());
  ASSERT_EQ(written.type(), expected.type());
  EXPECT_EQ(cv::norm(written, expected, cv::NORM_INF), 0.0);
}

// The offline step on a rendered pair at the desired pose: every correspondence is exact, the overlay is written,
// and the built-in ART-VS reports its default pairing (plain coarse, centred tiles).
TEST(Cli, ServoOnARenderedPairPrintsMatchesTwistAndOverlay) {
  const auto dir = std::filesystem::temp_directory_path() / "artvs_cli_test";
  const std::string d = (dir / "servo_desired.png").string(), depth = (dir / "servo_depth.npy").string(),
                    overlay = (dir / "servo_overlay.png").string();
  std::filesystem::remove(overlay);
  ASSERT_EQ(runArtvs("render --desired --out " + d + " --depth-out " + depth).code, 0);
  const CliRun r = runArtvs("servo --desired " + d + " --current " + d + " --depth " + depth +
                            " --intrinsics 1130.1787,1130.1787,720,540 --phase tiled --out " + overlay);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("backbones: builtin (coarse), builtin-centred (tiles)"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("phase: tiled"), std::string::npos) << r.output;
  // Exact pairs; the built-in default refines them to subpixel, whose parabola through an asymmetric correlation
  // peak may move a point by a few hundredths of a pixel.
  const auto at = r.output.find("mean pixel error: ");
  ASSERT_NE(at, std::string::npos) << r.output;
  EXPECT_LT(std::stod(r.output.substr(at + 18)), 0.05) << r.output;
  EXPECT_NE(r.output.find("twist (vx vy vz"), std::string::npos) << r.output;
  EXPECT_TRUE(std::filesystem::exists(overlay));
}

// ROI mode from the command line on a cluttered scene: the target's box in the desired view, the current box given
// or found by the built-in detector; every correspondence lies inside its box; bad boxes are clear errors.
TEST(Cli, ServoInTheRoiOfAClutteredScene) {
  const auto dir = std::filesystem::temp_directory_path() / "artvs_cli_test";
  std::filesystem::create_directories(dir);
  const std::string d = (dir / "roi_desired.png").string(), c = (dir / "roi_current.png").string(),
                    depth = (dir / "roi_depth.npy").string();
  const CliRun desired = runArtvs("render --clutter 3 --desired --out " + d);
  ASSERT_EQ(desired.code, 0) << desired.output;
  ASSERT_EQ(runArtvs("render --clutter 3 --pose-index 25 --out " + c + " --depth-out " + depth).code, 0);
  // "object 0 (target): box [W x H from (X, Y)]": the exact target box of the desired view.
  double w = 0, h = 0, x = 0, y = 0;
  ASSERT_EQ(std::sscanf(desired.output.c_str(), "object 0 (target): box [%lf x %lf from (%lf, %lf)]", &w, &h, &x, &y),
            4)
      << desired.output;
  const std::string box =
      std::to_string(x) + "," + std::to_string(y) + "," + std::to_string(w) + "," + std::to_string(h);
  const std::string common = " --desired " + d + " --current " + c + " --depth " + depth +
                             " --intrinsics 1130.1787,1130.1787,720,540 --roi " + box;
  for (const std::string& current_roi : {std::string(), std::string(" --current-roi 700,300,500,500")}) {
    const CliRun r = runArtvs("servo" + common + current_roi);
    ASSERT_EQ(r.code, 0) << r.output;
    EXPECT_NE(r.output.find(current_roi.empty() ? "(detected)" : "current [700.0, 300.0, 500.0, 500.0]"),
              std::string::npos)
        << r.output;
    double cb[4];
    const auto at = r.output.find("current [");
    ASSERT_NE(at, std::string::npos) << r.output;
    ASSERT_EQ(std::sscanf(r.output.c_str() + at, "current [%lf, %lf, %lf, %lf]", cb, cb + 1, cb + 2, cb + 3), 4);
    std::istringstream lines(r.output.substr(r.output.find("# tile")));
    std::string line;
    std::getline(lines, line);
    int pairs = 0;
    double cu, cv, du, dv, score;
    int tile;
    while (std::getline(lines, line) &&
           std::sscanf(line.c_str(), "%d %lf %lf %lf %lf %lf", &tile, &cu, &cv, &du, &dv, &score) == 6) {
      ++pairs;
      EXPECT_TRUE(cu >= cb[0] && cu <= cb[0] + cb[2] && cv >= cb[1] && cv <= cb[1] + cb[3]) << line;
      // The desired box padded by 0.1 of its size per side.
      EXPECT_TRUE(du >= x - 0.1 * w - 1 && du <= x + 1.1 * w + 1 && dv >= y - 0.1 * h - 1 && dv <= y + 1.1 * h + 1)
          << line;
    }
    EXPECT_GE(pairs, 4) << r.output;
  }
  // The target source a detector process: here `artvs detect --serve` shown the desired box (a user's wrapper of
  // LangSAM or SAM3 would answer a prompt instead), speaking the detector protocol.
  const std::string artvs = std::string(ARTVS_BINARY_DIR) + "/bin/artvs";
  const CliRun served = runArtvs("servo --desired " + d + " --current " + c + " --depth " + depth +
                                 " --intrinsics 1130.1787,1130.1787,720,540 --prompt 'the target' --detect-with '" +
                                 artvs + " detect --serve --reference " + d + " --box " + box + "'");
  ASSERT_EQ(served.code, 0) << served.output;
  EXPECT_NE(served.output.find("roi: desired ["), std::string::npos) << served.output;
  EXPECT_NE(served.output.find("(artvs-features-akaze+orb)"), std::string::npos) << served.output;
  EXPECT_NE(served.output.find("correspondences: "), std::string::npos) << served.output;
  EXPECT_NE(runArtvs("servo" + common + " --method orb").code, 0);
  const CliRun outside = runArtvs("servo --desired " + d + " --current " + c + " --depth " + depth +
                                  " --intrinsics 1130.1787,1130.1787,720,540 --roi 2000,0,100,100");
  EXPECT_NE(outside.code, 0);
  EXPECT_NE(outside.output.find("no pixel inside"), std::string::npos) << outside.output;
  const std::string small_mask = (dir / "roi_small_mask.png").string();
  ASSERT_TRUE(cv::imwrite(small_mask, cv::Mat(10, 10, CV_8UC1, cv::Scalar(255))));
  const CliRun bad_mask = runArtvs("servo" + common + " --roi-mask " + small_mask);
  EXPECT_NE(bad_mask.code, 0);
  EXPECT_NE(bad_mask.output.find("ROI mask is 10 x 10"), std::string::npos) << bad_mask.output;
}

// A C-RADIOv3 checkpoint folder goes wherever a backbone does (the fixture: random weights, so only the wiring is
// shown: an image matched against itself gives zero pixel error in both phases).
TEST(Cli, CRadioCheckpointFolderServesAsBackbone) {
  ARTVS_REQUIRE_SHARED(radio, "fixtures/vit/cradiov3_b16");
  const CliRun info = runArtvs("info --model " + radio.string());
  ASSERT_EQ(info.code, 0) << info.output;
  EXPECT_NE(info.output.find("type:            radio"), std::string::npos) << info.output;
  EXPECT_NE(info.output.find("4 CLS + 4 registers"), std::string::npos) << info.output;
  EXPECT_NE(info.output.find("final norm:      no"), std::string::npos) << info.output;
  const auto dir = std::filesystem::temp_directory_path() / "artvs_cli_test";
  std::filesystem::create_directories(dir);
  const std::string d = (dir / "radio_desired.png").string(), depth = (dir / "radio_depth.npy").string();
  ASSERT_EQ(runArtvs("render --desired --out " + d + " --depth-out " + depth).code, 0);
  for (const char* phase : {"coarse", "tiled"}) {
    const CliRun r =
        runArtvs("servo --backbone " + radio.string() + " --desired " + d + " --current " + d + " --depth " + depth +
                 " --intrinsics 1130.1787,1130.1787,720,540 --threads 2 --phase " + phase);
    ASSERT_EQ(r.code, 0) << r.output;
    EXPECT_NE(r.output.find("backbones: cradiov3_b16"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("mean pixel error: 0.00 px"), std::string::npos) << phase << ": " << r.output;
  }
  const CliRun bad = runArtvs("servo --backbone " + radio.string() + " --desired " + d + " --current " + d +
                              " --depth " + depth + " --intrinsics 1130.1787,1130.1787,720,540 --pos-interp official");
  EXPECT_NE(bad.code, 0);
}

// The committed records replay, run again alone: trials of results/ (ORB unperturbed and perturbed on the default
// poster; the Table I rows of ART-VS and the single pass on Hollywood with today's defaults; issue 45's camera-clock
// rows) and, from rows superseded since (one record each in tests/benchmark/data/replay; the whole rows are in git
// history, docs/results.md names the commit), ART-VS with the paper's alignment, with the issue-25 defaults, and on
// the default poster with the robust law, the coarse fallback and the model residual, each with the keys of the
// defaults that came after it named. Timings and peak memory are the machine's; floating-point fields agree to 1e-6
// relative (the records were made on an AVX-512 machine, whose fused operations differ in the last bits), everything
// else exactly.
namespace {

// A replayed record value against the committed one: equal, floats (in arrays and objects too) to 1e-6 relative.
// The build is -march=native: a record made on another CPU (AVX2 against AVX-512 here) differs in the last bits of
// float sums (measured 1e-8 relative in the alignment scores), never in counts, choices or stop reasons.
void expectSameRecordValue(const nlohmann::json& got, const nlohmann::json& want, const std::string& where) {
  if (want.is_number_float()) {
    ASSERT_TRUE(got.is_number()) << where;
    EXPECT_NEAR(got.get<double>(), want.get<double>(), 1e-6 * std::max(1.0, std::abs(want.get<double>()))) << where;
  } else if (want.is_array() || want.is_object()) {
    ASSERT_EQ(got.type(), want.type()) << where;
    ASSERT_EQ(got.size(), want.size()) << where;
    for (auto it = want.begin(); it != want.end(); ++it) {
      const std::string key = want.is_array() ? std::to_string(std::distance(want.begin(), it)) : it.key();
      const nlohmann::json& other = want.is_array() ? got[static_cast<size_t>(std::distance(want.begin(), it))]
                                                    : got.value(it.key(), nlohmann::json());
      expectSameRecordValue(other, it.value(), where + "/" + key);
    }
  } else {
    EXPECT_EQ(got, want) << where;
  }
}

}  // namespace

TEST(ReplaySlow, CommittedTrialsGiveTheirRecords) {
  const std::filesystem::path src(ARTVS_SOURCE_DIR);
  const std::string solvay = artvs::defaultPosterPath();
  struct Case {
    std::string record_file, args;
    int index;
    bool needs_shared;
  };
  const std::vector<Case> cases = {
      {"results/default-poster/orb.s5.jsonl", "--config configs/orb.yaml --poster " + solvay, 235, false},
      {"results/default-poster/orb-perturbed.s5.jsonl", "--config configs/orb-perturbed.yaml --poster " + solvay, 300,
       false},
      {"tests/benchmark/data/replay/artvs.builtin-tiledcentred.clean.fixed.s5.jsonl",
       "--method artvs --backbone builtin --tiled-backbone builtin-centred --label artvs-builtin-tiledcentred-fixed "
       "--poster ../shared/benchmark/hollywood/poster.png --clock fixed --alignment paper --refine-matches false "
       "--robust-control false",
       440, true},
      // The built-in defaults of issue 25 (fine alignment, refined tiled matches) with the plain law, named as its
      // campaign names them.
      {"tests/benchmark/data/replay/artvs.builtin-fine-refined.clean.fixed.s5.jsonl",
       "--method artvs --backbone builtin --tiled-backbone builtin-centred --label artvs-builtin-fine-refined-fixed "
       "--poster ../shared/benchmark/hollywood/poster.png --clock fixed --alignment fine --refine-matches true "
       "--robust-control false",
       200, true},
      // The robust law (issue 25): a record written with the key named, replayed without it (the default), with the
      // keys of the defaults that came after it named.
      {"tests/benchmark/data/replay/artvs.builtin-robust.solvay.perturbed.s25.jsonl",
       "--method artvs --backbone builtin --label artvs-builtin-robust --clock fixed --perturb --alignment fine "
       "--coarse-fallback-size 0 --robust-residual error --poster " +
           solvay,
       0, false},
      // The coarse fallback (issue 25), a trial whose native pass failed at iteration 21: replayed without its key.
      {"tests/benchmark/data/replay/artvs.builtin-fallback512.solvay.perturbed.sel.jsonl",
       "--method artvs --backbone builtin --label artvs-builtin-fallback512 --clock fixed --perturb --alignment fine "
       "--robust-residual error --poster " +
           solvay,
       40, false},
      // The model residual of the robust law (issue 25, session 28), replayed without its key (the default): the
      // trial whose error-norm weights settle 44 cm from the goal converges.
      {"tests/benchmark/data/replay/artvs.builtin-s25-robust-model.solvay.clean.sel.jsonl",
       "--method artvs --backbone builtin --label artvs-builtin-s25-robust-model --clock fixed --alignment fine "
       "--coarse-fallback-size 0 --max-iterations 700 --poster " +
           solvay,
       50, false},
      // The headline rows of issue 25 on Hollywood, written with the session-28 defaults named, replayed with none of
      // them: ART-VS perturbed and the single pass beside it.
      {"results/table1/artvs-perturbed.s5.jsonl",
       "--method artvs --backbone builtin --label artvs-builtin-model-fixed --clock fixed --perturb --overflow wrap "
       "--poster ../shared/benchmark/hollywood/poster.png",
       355, true},
      {"results/table1/vitvs.s5.jsonl",
       "--method vitvs --backbone builtin --label vitvs-builtin-rectified-fixed --clock fixed "
       "--poster ../shared/benchmark/hollywood/poster.png",
       330, true},
      // Issue 45 on the camera clock at the DINOv3-S cost and the robot's gains: the multi-rate loop, replayed from
      // its preset, and the synchronous loop beside it; their simulated times are compared too.
      {"results/camera_rate/artvs.builtin.multirate-ts-lean.g2.clean.s5.jsonl",
       "--config configs/artvs-builtin-multirate.yaml --label artvs-builtin-multirate-ts-lean-g2 "
       "--poster ../shared/benchmark/hollywood/poster.png",
       5, true},
      {"results/camera_rate/artvs.builtin.sync.g2.clean.s5.jsonl",
       "--method artvs --backbone builtin --label artvs-builtin-sync-g2 --clock camera:15 --method-cost 0.72 "
       "--coarse-cost 0.025 --loop sync --gain 2.0 --ema-alpha 0.4 --poster ../shared/benchmark/hollywood/poster.png",
       5, true}};
  for (const Case& c : cases) {
    if (c.needs_shared) {
      ARTVS_REQUIRE_SHARED(poster, "benchmark/hollywood/poster.png");
    }
    nlohmann::json committed;
    std::ifstream in(src / c.record_file);
    for (std::string line; std::getline(in, line);)
      if (const auto j = nlohmann::json::parse(line); j["index"] == c.index) committed = j;
    ASSERT_FALSE(committed.is_null()) << c.record_file << " has no trial " << c.index;
    const auto out = std::filesystem::temp_directory_path() / "artvs_cli_test" / ("replay_" + std::to_string(c.index));
    std::filesystem::create_directories(out.parent_path());
    std::filesystem::remove(out);
    // From the repository root, as the campaign ran (the Hollywood record names its poster relative to it).
    const CliRun r =
        runArtvs("sim " + c.args + " --index " + std::to_string(c.index) + " --threads 1 --quiet --out " + out.string(),
                 src.string(), 300);
    ASSERT_EQ(r.code, 0) << r.output;
    std::ifstream replay_in(out);
    std::string line;
    ASSERT_TRUE(std::getline(replay_in, line));
    const nlohmann::json replay = nlohmann::json::parse(line);
    for (const auto& [key, value] : committed.items()) {
      // Times are the machine's, except the simulated ones of a camera clock with a given method cost.
      const bool given_cost = committed.contains("method_cost") && committed["method_cost"].is_number();
      const bool simulated = key == "sim_time_s" || key == "goal_time_s" || key == "refresh_age_s";
      if ((key.ends_with("_s") && !(given_cost && simulated)) || key == "peak_rss_mb") continue;
      ASSERT_TRUE(replay.contains(key)) << key;
      expectSameRecordValue(replay[key], value, c.record_file + " trial " + std::to_string(c.index) + " " + key);
    }
  }
}
