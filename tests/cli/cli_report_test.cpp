// `twopass report`: the comparison page as a file (its data, its numbers against `twopass
// compare`, nothing it would fetch), and bad input refused with exit 1 and no page written.
// The page in a browser: tests/report/check_page.py.
#include <gtest/gtest.h>

#include "cli_runner.h"

namespace twopass::test {
namespace {

namespace fs = std::filesystem;

// Three renders of the tiny scene, made once and copied into each test's folder: a.exr (path,
// 4 spp), b.exr (path, 1 spp, another seed), ref.exr (path, 32 spp). ctest runs every test in
// its own process, in parallel: the first to need them renders them in a folder of its own and
// renames it into place; the tests only compare the page with these files, whichever run made them.
class CliReport : public testing::Test {
 protected:
  static fs::path inputs() { return fs::path(TWOPASS_BINARY_DIR) / "test-output" / "cli" / "report-inputs"; }
  static void render(const fs::path& dir, const std::string& name, const std::string& arguments) {
    const CommandResult r = runTwopass("render tiny.gltf --method path --quiet -o " + name + " " + arguments, dir);
    ASSERT_EQ(r.exitCode, 0) << r.err;
  }
  static void SetUpTestSuite() {
    if (fs::exists(inputs() / "ref.exr")) return;
    const fs::path dir = freshTestDir("report-inputs-" + std::to_string(getpid()));
    writeTinyScene(dir);
    render(dir, "a.exr", "--spp 4 --resolution 24x16");
    render(dir, "b.exr", "--spp 1 --seed 7 --resolution 24x16");
    render(dir, "ref.exr", "--spp 32 --resolution 24x16");
    std::error_code taken;  // another process was first
    fs::rename(dir, inputs(), taken);
    if (taken) fs::remove_all(dir);
  }
  void SetUp() override {
    ASSERT_TRUE(fs::exists(inputs() / "ref.exr"));
    dir_ = freshTestDir(std::string("report-") + testing::UnitTest::GetInstance()->current_test_info()->name());
    for (const std::string file : {"tiny.gltf", "a.exr", "b.exr", "ref.exr"}) fs::copy_file(inputs() / file, dir_ / file);
  }
  void render(const std::string& name, const std::string& arguments) { render(dir_, name, arguments); }
  // The page's embedded data (the JSON of <script id="page-data">).
  nlohmann::json pageData(const fs::path& page) {
    const std::string html = readText(page);
    const std::string open = "<script type=\"application/json\" id=\"page-data\">";
    const size_t start = html.find(open);
    EXPECT_NE(start, std::string::npos);
    const size_t end = html.find("</script>", start);
    return nlohmann::json::parse(html.substr(start + open.size(), end - start - open.size()));
  }
  // The command fails with exit 1 naming `named`, and leaves `page` (and no temporary) behind.
  void expectRefused(const std::string& arguments, const std::string& named) {
    const CommandResult r = runTwopass("report " + arguments, dir_);
    EXPECT_EQ(r.exitCode, 1) << r.err;
    EXPECT_NE(r.err.find(named), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "page.html"));
    for (const auto& entry : fs::directory_iterator(dir_))
      EXPECT_NE(entry.path().filename().string().rfind(".page", 0), 0u) << entry.path();
  }
  fs::path dir_;
};

TEST_F(CliReport, PageHoldsEveryImageWithTheNumbersOfCompare) {
  const CommandResult r = runTwopass("report a.exr b.exr --reference ref.exr -o page.html", dir_);
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.err.find("wrote page.html"), std::string::npos) << r.err;
  const nlohmann::json data = pageData(dir_ / "page.html");
  EXPECT_EQ(data["width"], 24);
  EXPECT_EQ(data["height"], 16);
  EXPECT_EQ(data["title"], "tiny.gltf, camera " + data["frames"][0]["images"][0]["metadata"]["camera"].get<std::string>());
  ASSERT_EQ(data["frames"].size(), 1u);
  const nlohmann::json& images = data["frames"][0]["images"];
  ASSERT_EQ(images.size(), 3u);
  EXPECT_EQ(images[0]["label"], "path");
  EXPECT_EQ(images[1]["label"], "path (b.exr)");  // two of one method: told apart by file
  EXPECT_EQ(images[2]["label"], "reference");
  EXPECT_EQ(images[2]["role"], "reference");
  EXPECT_EQ(images[0]["metadata"]["spp"], "4");
  EXPECT_EQ(images[1]["metadata"]["seed"], "7");
  for (const std::string image : {"a.exr", "b.exr"}) {
    const CommandResult compare = runTwopass("compare " + image + " ref.exr --json", dir_);
    ASSERT_EQ(compare.exitCode, 0) << compare.err;
    const nlohmann::json expected = nlohmann::json::parse(compare.out);
    const nlohmann::json& stats = images[image == "a.exr" ? 0 : 1]["stats"];
    EXPECT_EQ(stats["relativeMse"], expected["relativeMse"]) << image;
    EXPECT_EQ(stats["meanRelativeBias"], expected["meanRelativeBias"]) << image;
    EXPECT_EQ(stats["rmse"], expected["rmse"]) << image;
  }
  EXPECT_FALSE(images[2].contains("stats"));
  EXPECT_GT(data["lut"]["codes"].get<std::string>().size(), 100u);
}

TEST_F(CliReport, PageFetchesNothing) {
  ASSERT_EQ(runTwopass("report a.exr --title 'A <b>kitchen</b> & \"more\"' -o page.html", dir_).exitCode, 0);
  const std::string html = readText(dir_ / "page.html");
  for (const std::string outside : {"http:", "https:", "src=", "@import", "url("})
    EXPECT_EQ(html.find(outside), std::string::npos) << outside;
  EXPECT_NE(html.find("Content-Security-Policy"), std::string::npos);
  // The title is escaped in the HTML and stays itself in the data.
  EXPECT_NE(html.find("<title>A &lt;b&gt;kitchen&lt;/b&gt; &amp; &quot;more&quot;</title>"), std::string::npos);
  EXPECT_EQ(pageData(dir_ / "page.html")["title"], "A <b>kitchen</b> & \"more\"");
}

TEST_F(CliReport, BatchPageHasEveryFrame) {
  fs::copy_file(dir_ / "a.exr", dir_ / "frame.0001.exr");
  fs::copy_file(dir_ / "b.exr", dir_ / "frame.0002.exr");
  const CommandResult r = runTwopass("report 'frame.####.exr' --frames 1-2 --reference ref.exr -o page.html", dir_);
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const nlohmann::json data = pageData(dir_ / "page.html");
  ASSERT_EQ(data["frames"].size(), 2u);
  EXPECT_EQ(data["frames"][0]["number"], 1);
  EXPECT_EQ(data["frames"][1]["number"], 2);
  EXPECT_EQ(data["frames"][1]["images"][0]["metadata"]["seed"], "7");
  EXPECT_EQ(data["frames"][1]["images"][1]["label"], "reference");
}

TEST_F(CliReport, MissingImageRefused) { expectRefused("a.exr missing.exr -o page.html", "'missing.exr' does not exist"); }

TEST_F(CliReport, MissingFrameOfBatchRefused) {
  fs::copy_file(dir_ / "a.exr", dir_ / "frame.0001.exr");
  expectRefused("'frame.####.exr' --frames 1-2 -o page.html", "'frame.0002.exr' does not exist");
}

TEST_F(CliReport, ImagesOfDifferentSizesRefused) {
  render("small.exr", "--spp 1 --resolution 12x8");
  expectRefused("a.exr small.exr -o page.html", "'small.exr' is 12 x 8, but 'a.exr' is 24 x 16");
  expectRefused("a.exr --reference small.exr -o page.html", "'a.exr' is 24 x 16, but 'small.exr' is 12 x 8");
}

TEST_F(CliReport, NonExrRefusedEvenNamedExr) {
  render("picture.png", "--spp 1 --resolution 24x16");
  expectRefused("a.exr picture.png -o page.html", "'picture.png' is not an OpenEXR file");
  fs::copy_file(dir_ / "picture.png", dir_ / "disguised.exr");
  expectRefused("disguised.exr -o page.html", "'disguised.exr' is not an OpenEXR file");
}

TEST_F(CliReport, BadOptionsRefused) {
  expectRefused("a.exr -o page.png", "a report page ends in .html");
  expectRefused("a.exr -o missing-folder/page.html", "folder 'missing-folder' does not exist");
  expectRefused("a.exr", "no output page given");
  expectRefused("-o page.html", "no image given");
  expectRefused("a.exr --frames 1-2 -o page.html", "'a.exr' has no frame placeholder");
  expectRefused("a.exr --frames 2-1 -o page.html", "--frames");
}

TEST_F(CliReport, FailedRunKeepsTheEarlierPage) {
  ASSERT_EQ(runTwopass("report a.exr -o page.html", dir_).exitCode, 0);
  const std::string before = readText(dir_ / "page.html");
  const CommandResult r = runTwopass("report a.exr missing.exr -o page.html", dir_);
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_EQ(readText(dir_ / "page.html"), before);
}

}  // namespace
}  // namespace twopass::test
