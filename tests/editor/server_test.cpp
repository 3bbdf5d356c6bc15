// The editor's server API through a real HTTP client on 127.0.0.1: the token, the Host check,
// that no request reaches a file, the body limit, Save (corrections file and re-aligned
// outputs), recovery, and a busy port. The take is test_audio/LJ001-0001 with the energy
// aligner (fast, no model needed).
#include <httplib.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "speaku2/core/error.hpp"
#include "speaku2/core/timing_io.hpp"
#include "speaku2/editor/server.hpp"
#include "speaku2/editor/take.hpp"
#include "scratch_dir.hpp"

namespace speaku2::editor {
namespace {
using ::testing::HasSubstr;
using ::testing::Not;

namespace fs = std::filesystem;
using nlohmann::json;
using test::ScratchDir;

std::string readFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

pipeline::SyncOptions energyOptions() {
  pipeline::SyncOptions o;
  o.aligner = "energy";
  o.review = true;
  return o;
}

class EditorServer : public ::testing::Test {
 protected:
  void SetUp() override {
    scratch_.emplace(std::string("editor_") + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    dir_ = scratch_->path();
    TakeSource s;
    s.audioPath = fs::path(SPEAKU2_SOURCE_DIR) / "test_audio" / "LJ001-0001.wav";
    s.scriptText = readFile(fs::path(SPEAKU2_SOURCE_DIR) / "test_audio" / "LJ001-0001.txt");
    s.outDir = dir_ / "out";
    s.name = "take";
    session_ = std::make_unique<pipeline::Session>(energyOptions());
    takes_.push_back(std::make_unique<Take>(*session_, s));
    takes_[0]->open();
    server_ = std::make_unique<Server>(takes_, 0);
    server_->bind();
    thread_ = std::thread([this] { server_->run(); });
    server_->waitUntilReady();
    client_ = std::make_unique<httplib::Client>("127.0.0.1", server_->port());
    prefix_ = "/" + server_->token() + "/";
  }
  void TearDown() override {
    server_->stop();
    thread_.join();
  }

  json takeState() {
    auto r = client_->Get(prefix_ + "api/take/0");
    EXPECT_TRUE(r);
    EXPECT_EQ(r->status, 200);
    return json::parse(r->body);
  }

  std::optional<ScratchDir> scratch_;
  fs::path dir_;
  std::unique_ptr<pipeline::Session> session_;
  std::vector<std::unique_ptr<Take>> takes_;
  std::unique_ptr<Server> server_;
  std::thread thread_;
  std::unique_ptr<httplib::Client> client_;
  std::string prefix_;
};

TEST_F(EditorServer, EveryRequestNeedsTheToken) {
  const std::string other(32, '0');
  const std::vector<std::string> refused = {"/", "/index.html", "/api/queue", "/api/take/0/audio.wav",
                                            "/" + other + "/api/queue", "/" + server_->token().substr(0, 31) + "/api/queue",
                                            "/" + server_->token() + "0/api/queue"};
  for (const auto& path : refused) {
    auto r = client_->Get(path);
    ASSERT_TRUE(r) << path;
    EXPECT_EQ(r->status, 403) << path;
    EXPECT_THAT(r->body, HasSubstr("lacks this session's token")) << path;
  }
  auto ok = client_->Get(prefix_ + "api/queue");
  ASSERT_TRUE(ok);
  EXPECT_EQ(ok->status, 200);
  const json queue = json::parse(ok->body);
  ASSERT_EQ(queue.size(), 1u);
  EXPECT_EQ(queue[0]["name"], "take");
  EXPECT_EQ(queue[0]["words"], 27);
}

TEST_F(EditorServer, AnotherHostNameIsRefused) {
  auto r = client_->Get(prefix_ + "api/queue", {{"Host", "attacker.example:" + std::to_string(server_->port())}});
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 403);
  EXPECT_THAT(r->body, HasSubstr("answers only http://127.0.0.1"));
}

TEST_F(EditorServer, ThePageComesFromTheBinaryWithItsSafetyHeaders) {
  auto r = client_->Get(prefix_);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  EXPECT_THAT(r->body, HasSubstr("<script type=\"module\" src=\"editor.js\">"));
  EXPECT_EQ(r->get_header_value("Referrer-Policy"), "no-referrer");
  EXPECT_THAT(r->get_header_value("Content-Security-Policy"), HasSubstr("script-src 'self'"));
  auto three = client_->Get(prefix_ + "vendor/three.module.js");
  ASSERT_TRUE(three);
  EXPECT_EQ(three->status, 200);
  EXPECT_GT(three->body.size(), 100000u);
  // The loader imports three.js by a relative path (the page has no import map).
  auto loader = client_->Get(prefix_ + "vendor/jsm/loaders/GLTFLoader.js");
  ASSERT_TRUE(loader);
  EXPECT_THAT(loader->body, HasSubstr("from '../../three.module.js'"));
  EXPECT_THAT(loader->body, Not(HasSubstr("from 'three'")));
}

TEST_F(EditorServer, NoRequestReachesAFile) {
  // Files next to the outputs and elsewhere, by every spelling a path could take.
  for (const std::string path : {"../../../../etc/passwd", "%2e%2e/%2e%2e/etc/passwd", "api/take/0/../../../etc/passwd",
                                 "out/take.words.tsv", "api/take/1", "api/take/-1", "api/take/0x0", "api/take/0/words.tsv",
                                 "api/take/0/..%2f..%2ftake.words.tsv", "vendor/../../CMakeLists.txt", "api/file?path=/etc/passwd"}) {
    auto r = client_->Get(prefix_ + path);
    ASSERT_TRUE(r) << path;
    EXPECT_TRUE(r->status == 404 || r->status == 400 || r->status == 403) << path << ": " << r->status;
    EXPECT_THAT(r->body, Not(HasSubstr("root:"))) << path;
    EXPECT_THAT(r->body, Not(HasSubstr("Printing"))) << path;
  }
}

TEST_F(EditorServer, ABodyOverTheLimitIsRefused) {
  const std::string big(kMaxBodyBytes + 1, ' ');
  auto r = client_->Put(prefix_ + "api/take/0/recovery", big, "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 413);
  EXPECT_FALSE(fs::exists(takeFiles(dir_ / "out", "take").recovery));
}

TEST_F(EditorServer, SaveWritesTheCorrectionsAndReAlignsAroundThem) {
  json state = takeState();
  ASSERT_EQ(state["words"].size(), 27u);
  json words = json::array();
  for (const auto& w : state["words"]) words.push_back({{"start", w["start"]}, {"end", w["end"]}, {"emotion", ""}});
  const double movedEnd = std::round((state["words"][5]["end"].get<double>() + 0.12) * 1000.0) / 1000.0;
  words[5]["end"] = movedEnd;
  words[2]["emotion"] = "happy";
  words[2]["dominance"] = 0.7;
  auto r = client_->Post(prefix_ + "api/take/0/save", json{{"words", words}}.dump(), "application/json");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200) << r->body;
  const json saved = json::parse(r->body);
  // The corrections file holds the page's times, the dominance and the emotion.
  const auto corrections = core::readChart(dir_ / "out" / "take.edit.json", 24.0);
  ASSERT_EQ(corrections.words.size(), 27u);
  EXPECT_DOUBLE_EQ(corrections.words[5].endSec, movedEnd);
  EXPECT_EQ(corrections.words[2].emotion, "happy");
  // The outputs: the moved word exactly there, its neighbour re-aligned after it, the review
  // says what happened.
  const auto out = core::readChart(dir_ / "out" / "take.words.tsv", 24.0);
  EXPECT_NEAR(out.words[5].endSec, movedEnd, 1e-6);
  EXPECT_GE(out.words[6].startSec, movedEnd - 1e-6);
  EXPECT_EQ(out.words[2].emotion, "happy");
  ASSERT_TRUE(out.words[2].dominance.has_value());
  EXPECT_DOUBLE_EQ(*out.words[2].dominance, 0.7);
  EXPECT_THAT(readFile(dir_ / "out" / "take.review.txt"), HasSubstr("1 corrected"));
  EXPECT_EQ(saved["state"]["words"][5]["edit"], "corrected");
  EXPECT_EQ(saved["state"]["words"][5]["locked"], true);
  EXPECT_EQ(saved["state"]["words"][6]["edit"], "realigned");
  EXPECT_FALSE(saved["written"].empty());
  // Keys of the saved timing, both strategies.
  for (const char* strategy : {"natural", "classic"}) {
    auto k = client_->Get(prefix_ + "api/take/0/keys?strategy=" + strategy);
    ASSERT_TRUE(k);
    EXPECT_EQ(k->status, 200);
    EXPECT_EQ(json::parse(k->body)["strategy"], strategy);
  }
}

TEST_F(EditorServer, ASaveWithBadTimesNamesTheWordAndWritesNothing) {
  json state = takeState();
  json words = json::array();
  for (const auto& w : state["words"]) words.push_back({{"start", w["start"]}, {"end", w["end"]}});
  words[3]["end"] = 99.0;
  const std::string before = readFile(dir_ / "out" / "take.words.tsv");
  auto r = client_->Post(prefix_ + "api/take/0/save", json{{"words", words}}.dump(), "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 400);
  EXPECT_THAT(json::parse(r->body)["error"].get<std::string>(), HasSubstr("word 4 'only': times")) << r->body;
  EXPECT_EQ(readFile(dir_ / "out" / "take.words.tsv"), before);
  words.erase(words.size() - 1);
  r = client_->Post(prefix_ + "api/take/0/save", json{{"words", words}}.dump(), "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 400);
  EXPECT_THAT(r->body, HasSubstr("26 words sent, the take has 27"));
  r = client_->Post(prefix_ + "api/take/0/save", "not json", "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 400);
}

TEST_F(EditorServer, RecoveryIsKeptUntilSaved) {
  const fs::path recovery = takeFiles(dir_ / "out", "take").recovery;
  auto bad = client_->Put(prefix_ + "api/take/0/recovery", "{not json", "application/json");
  ASSERT_TRUE(bad);
  EXPECT_EQ(bad->status, 400);
  auto r = client_->Put(prefix_ + "api/take/0/recovery", R"({"version":1,"edit":{"words":[]}})", "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  EXPECT_TRUE(fs::exists(recovery));
  EXPECT_EQ(takeState()["recovery"]["version"], 1);
  auto d = client_->Delete(prefix_ + "api/take/0/recovery");
  ASSERT_TRUE(d);
  EXPECT_FALSE(fs::exists(recovery));
  EXPECT_TRUE(takeState()["recovery"].is_null());
}

TEST_F(EditorServer, ABusyPortSaysSo) {
  Server second(takes_, server_->port());
  try {
    second.bind();
    FAIL() << "bound a port already in use";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "edit: cannot listen on 127.0.0.1:" + std::to_string(server_->port()) +
                                         ": the port is in use (another speaku2 edit?) or not allowed; pick another "
                                         "with --port N, or --port 0 for any free one");
  }
}

TEST_F(EditorServer, WaveformAndSpectrogramCoverTheRecording) {
  const json state = takeState();
  const double seconds = state["audioSec"];
  auto peaks = client_->Get(prefix_ + "api/take/0/peaks");
  ASSERT_TRUE(peaks);
  const std::size_t bins = peaks->body.size() / 2;
  EXPECT_NEAR(double(bins) * Take::kPeakBinSamples / 16000.0, seconds, 0.01);
  int loud = 0;
  for (std::size_t b = 0; b < bins; ++b) loud += std::abs(int(static_cast<signed char>(peaks->body[2 * b + 1]))) > 30;
  EXPECT_GT(loud, int(bins / 10));  // speech, not silence
  auto spec = client_->Get(prefix_ + "api/take/0/spectrogram");
  ASSERT_TRUE(spec);
  EXPECT_NEAR(double(spec->body.size() / 129) * 0.01, seconds, 0.02);
  EXPECT_FALSE(state["onsets"].empty());
  auto wav = client_->Get(prefix_ + "api/take/0/audio.wav");
  ASSERT_TRUE(wav);
  EXPECT_EQ(wav->body.substr(0, 4), "RIFF");
}

TEST(EditorQueue, AFolderWithoutTakesSaysWhatToDo) {
  const ScratchDir dir("editor_empty_queue");
  EXPECT_THAT([&] { (void)findTakes(dir.path()); },
              ::testing::ThrowsMessage<InputError>(::testing::HasSubstr("holds no take (no .speaku2/NAME.history.tsv)")));
}

// `edit OUTDIR`: the takes with suspected mismatches come first, then those with the most
// low-confidence words, then the rest by name; sub-folders of a batch are takes too.
TEST(EditorQueue, FlaggedTakesComeFirst) {
  const ScratchDir dir("editor_queue_order");
  const fs::path audio = fs::path(SPEAKU2_SOURCE_DIR) / "test_audio" / "LJ001-0001.wav";
  // NAME -> review rows' issues (NAME.review.tsv: word, issue, ...).
  const std::vector<std::pair<std::string, std::vector<std::string>>> takes = {
      {"a_clean", {"ok", "ok"}},
      {"b_low", {"low-confidence", "ok"}},
      {"c_lower", {"low-confidence", "low-confidence", "ok"}},
      {"d_mismatch", {"mismatch", "ok"}},
      {"sub/e_clean", {"ok"}},
  };
  for (const auto& [name, issues] : takes) {
    TakeSource s;
    s.audioPath = audio;
    s.scriptText = "printing";
    s.outDir = dir.path();
    s.name = name;
    const fs::path p = dir.path() / name;
    fs::create_directories(p.parent_path() / ".speaku2");
    std::ofstream(p.parent_path() / ".speaku2" / (p.filename().string() + ".history.tsv")) << "# history\n";
    writeTakeRecord(s);
    std::ofstream review(p.parent_path() / (p.filename().string() + ".review.tsv"));
    review << "word\tissue\tdetail\n";
    for (const auto& issue : issues) review << "printing\t" << issue << "\tx\n";
  }
  std::vector<std::string> order;
  for (const auto& t : findTakes(dir.path())) order.push_back(t.name);
  EXPECT_EQ(order, (std::vector<std::string>{"d_mismatch", "c_lower", "b_low", "a_clean", "sub/e_clean"}));
}

}  // namespace
}  // namespace speaku2::editor
