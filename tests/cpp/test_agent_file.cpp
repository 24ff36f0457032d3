// The policy file (agent_file.hpp): every kind of agent and both solvers round-trip so that the
// loaded agent continues bit for bit; the reader refuses truncated, changed, foreign and newer
// files with InvalidArgument naming the file, and ignores records it does not know.
#include "lspi/agent_file.hpp"
#include "lspi/checkpoint.hpp"
#include "lspi/continuous_oklspi.hpp"
#include "lspi/sparse_agents.hpp"

#include "test_support.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>
#include <vector>

namespace {

using lspi::Index;
using lspi::Vector;

std::string temp_path(const std::string& name) { return ::testing::TempDir() + "/" + name; }

std::unique_ptr<lspi::OnlineAgent> make(const std::string& kind, lspi::Solver solver) {
  lspi::LearningParameters p;
  p.gamma = 0.95;
  p.seed = 3;
  p.solver = solver;
  const lspi::DictionaryParameters d{"coherence", 0.5, 1.0};
  if (kind == "olspi") {
    const lspi::Matrix centers = lspi::rbf_grid(Vector::Constant(2, -1.0), Vector::Constant(2, 1.0), {4, 4});
    return std::make_unique<lspi::Olspi>(lspi::RbfFeatures(centers, Vector::Constant(2, 0.2)),
                                         std::make_unique<lspi::ChebyshevActions>(-1.0, 1.0, 2), p);
  }
  if (kind == "oklspi")
    return std::make_unique<lspi::Oklspi>(2, lspi::DiscreteActions({-1.0, 0.0, 1.0}), Vector::Constant(3, 0.1), p, d);
  if (kind == "continuous-oklspi")  // issue 14: the action interval, written as Chebyshev degree 0
    return std::make_unique<lspi::ContinuousOklspi>(2, -1.0, 1.0, Vector::Constant(3, 0.3), p, d);
  return std::make_unique<lspi::Aolspi>(2, std::make_unique<lspi::ChebyshevActions>(-1.0, 1.0, 2),
                                        Vector::Constant(2, 0.05), p, d);
}

void feed(lspi::OnlineAgent& agent, int n, std::uint64_t seed) {
  lspi::Rng rng(seed);
  Vector s(2), s2(2);
  for (int t = 0; t < n; ++t) {
    s << rng.uniform(-1, 1), rng.uniform(-1, 1);
    s2 = s * 0.9;
    const double a = agent.act(s, 0.5);
    agent.update(s, a, -s.squaredNorm(), s2, false);
  }
}

std::string bytes_of(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}
void write_bytes(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

class RoundTrip : public ::testing::TestWithParam<std::tuple<std::string, lspi::Solver>> {};

TEST_P(RoundTrip, TheLoadedAgentContinuesBitForBit) {
  const auto [kind, solver] = GetParam();
  auto agent = make(kind, solver);
  feed(*agent, 123, 1);  // 123: a Sherman-Morrison term is pending between solves
  const std::string path = temp_path(kind + lspi::solver_name(solver) + ".lspi");
  lspi::save(*agent, path);
  auto loaded = lspi::load(path);
  EXPECT_EQ(loaded->name(), agent->name());
  EXPECT_EQ(dynamic_cast<const lspi::ContinuousOklspi*>(loaded.get()) != nullptr, kind == "continuous-oklspi");
  EXPECT_TRUE(lspi::same_configuration(*agent, *loaded));
  EXPECT_EQ(loaded->steps(), agent->steps());
  EXPECT_EQ(loaded->td().theta(), agent->td().theta());
  feed(*agent, 80, 2);
  feed(*loaded, 80, 2);
  EXPECT_EQ(loaded->td().theta(), agent->td().theta());
  EXPECT_EQ(loaded->dictionary_size(), agent->dictionary_size());
  const Vector s = Vector::Constant(2, 0.3);
  EXPECT_EQ(loaded->greedy(s), agent->greedy(s));
  EXPECT_EQ(loaded->act(s, 0.5), agent->act(s, 0.5));  // the generator too
  std::remove(path.c_str());
}

// The sparse agents' file (system.kind = "sparse", A's blocks): loaded, they continue bit for bit.
TEST(AgentFile, SparseAgentsContinueBitForBit) {
  lspi::LearningParameters p;
  p.seed = 4;
  const lspi::DictionaryParameters d{"coherence", 0.5, 1.0, "wendland", 2.5};
  std::vector<std::unique_ptr<lspi::OnlineAgent>> agents;
  agents.push_back(std::make_unique<lspi::SparseAolspi>(2, std::make_unique<lspi::ChebyshevActions>(-1.0, 1.0, 2),
                                                        Vector::Constant(2, 0.05), p, d));
  agents.push_back(std::make_unique<lspi::SparseOklspi>(2, lspi::DiscreteActions({-1.0, 0.0, 1.0}),
                                                        Vector::Constant(3, 0.1), p, d));
  for (auto& agent : agents) {
    feed(*agent, 123, 1);
    const std::string path = temp_path("sparse-" + agent->name() + ".lspi");
    lspi::save(*agent, path);
    auto loaded = lspi::load(path);
    EXPECT_STREQ(loaded->system_kind(), "sparse");
    EXPECT_TRUE(lspi::same_configuration(*agent, *loaded));
    const auto& a = dynamic_cast<const lspi::SparseKernelAgent&>(*agent);
    const auto& b = dynamic_cast<const lspi::SparseKernelAgent&>(*loaded);
    EXPECT_EQ(b.system().theta(), a.system().theta());
    feed(*agent, 80, 2);
    feed(*loaded, 80, 2);
    EXPECT_EQ(b.system().theta(), a.system().theta());
    EXPECT_EQ(b.system().dense_A(), a.system().dense_A());
    EXPECT_EQ(loaded->dictionary_size(), agent->dictionary_size());
    EXPECT_GT(agent->dictionary_size(), 5);
    const Vector s = Vector::Constant(2, 0.3);
    EXPECT_EQ(loaded->act(s, 0.5), agent->act(s, 0.5));
    // A dense agent of the same kernel has another configuration (the system kind is recorded).
    std::remove(path.c_str());
  }
  lspi::Aolspi dense(2, std::make_unique<lspi::ChebyshevActions>(-1.0, 1.0, 2), Vector::Constant(2, 0.05), p, d);
  EXPECT_FALSE(lspi::same_configuration(dense, *agents[0]));
}

INSTANTIATE_TEST_SUITE_P(AgentFile, RoundTrip,
                         ::testing::Combine(::testing::Values("olspi", "oklspi", "continuous-oklspi", "aolspi"),
                                            ::testing::Values(lspi::Solver::Direct, lspi::Solver::ShermanMorrison)));

TEST(AgentFile, TheCrcIsZlibsCrc32) {
  const std::string text = "123456789";  // the standard check value of CRC-32/ISO-HDLC
  EXPECT_EQ(lspi::crc32(reinterpret_cast<const unsigned char*>(text.data()), text.size()), 0xCBF43926u);
  // 1 MiB of 0xFF bytes, and of zeros: the values of zlib.crc32 (Python), an independent oracle
  // for the folding path (used from 64 bytes on where the CPU has it).
  const std::vector<unsigned char> ones(1u << 20, 0xFF), zeros(1u << 20, 0);
  EXPECT_EQ(lspi::crc32(ones.data(), ones.size()), 0x956BAC74u);
  EXPECT_EQ(lspi::crc32(zeros.data(), zeros.size()), 0xA738EA1Cu);
}

// The carry-less-multiplication path and the tables agree for every length and alignment, in one
// call and continued over two.
TEST(AgentFile, BothCrcImplementationsAgree) {
  std::vector<unsigned char> data(5000);
  std::uint64_t state = 12345;
  for (auto& byte : data) {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    byte = static_cast<unsigned char>(state >> 56);
  }
  for (std::size_t offset = 0; offset < 16; ++offset)
    for (std::size_t size = 0; size + offset <= 600; ++size)
      ASSERT_EQ(lspi::crc32(data.data() + offset, size), lspi::detail::crc32_tables(data.data() + offset, size, 0))
          << "offset " << offset << " size " << size;
  const std::uint32_t whole = lspi::detail::crc32_tables(data.data(), data.size(), 0);
  EXPECT_EQ(lspi::crc32(data.data(), data.size()), whole);
  for (std::size_t split : {0u, 1u, 63u, 64u, 65u, 1000u, 4999u})
    EXPECT_EQ(lspi::crc32(data.data() + split, data.size() - split, lspi::crc32(data.data(), split)), whole);
  std::printf("crc32 uses carry-less multiplication: %s\n", lspi::detail::crc32_uses_clmul() ? "yes" : "no");
}

TEST(AgentFile, DamagedForeignAndNewerFilesAreRefusedNamingTheFile) {
  auto agent = make("aolspi", lspi::Solver::Direct);
  feed(*agent, 50, 4);
  const std::string path = temp_path("damaged.lspi");
  lspi::save(*agent, path);
  const std::string good = bytes_of(path);
  auto refused = [&](const std::string& bytes, const std::string& why) {
    write_bytes(path, bytes);
    try {
      lspi::load(path);
      ADD_FAILURE() << "loaded a file that should be refused: " << why;
    } catch (const std::invalid_argument& error) {
      const std::string message = error.what();
      EXPECT_NE(message.find(path), std::string::npos) << message;
      EXPECT_NE(message.find(why), std::string::npos) << message;
    }
  };
  refused(good.substr(0, good.size() / 2), "CRC-32");
  std::string flipped = good;
  flipped[flipped.size() / 2] ^= 0x10;
  refused(flipped, "CRC-32");
  refused("PK\x03\x04 an npz", "header");
  refused("", "header");
  // A newer major version, with a CRC that matches: refused by the version check itself.
  std::string newer = good.substr(0, good.size() - 4);
  newer[8] = 2;
  const std::uint32_t crc = lspi::crc32(reinterpret_cast<const unsigned char*>(newer.data()), newer.size());
  for (int i = 0; i < 4; ++i) newer.push_back(static_cast<char>((crc >> (8 * i)) & 0xFF));
  refused(newer, "format version 2");
  EXPECT_THROW(lspi::load(temp_path("does-not-exist.lspi")), std::invalid_argument);
  std::remove(path.c_str());
}

TEST(AgentFile, UnknownRecordsAreIgnoredAndInconsistentOnesRefused) {
  auto agent = make("aolspi", lspi::Solver::Direct);
  feed(*agent, 60, 5);
  lspi::RecordFile records = lspi::agent_records(*agent);
  records.put_text("a.future.record", "written by a newer minor version");
  const std::string path = temp_path("records.lspi");
  records.write(path);
  lspi::RecordFile all;
  const auto loaded = lspi::load(path, &all);
  EXPECT_EQ(loaded->td().theta(), agent->td().theta());
  EXPECT_EQ(all.text("a.future.record"), "written by a newer minor version");

  lspi::RecordFile bad = lspi::agent_records(*agent);
  bad.put_vector("theta", Vector::Zero(agent->feature_count() + 1));
  bad.write(path);
  EXPECT_THROW(lspi::load(path), std::invalid_argument);
  bad = lspi::agent_records(*agent);
  bad.put_text("kind", "dqn");
  bad.write(path);
  EXPECT_THROW(lspi::load(path), std::invalid_argument);
  bad = lspi::agent_records(*agent);
  bad.put_integer("steps", -1);
  bad.write(path);
  EXPECT_THROW(lspi::load(path), std::invalid_argument);
  bad = lspi::agent_records(*agent);
  bad.put("learning.gamma", 1.5);
  bad.write(path);
  EXPECT_THROW(lspi::load(path), std::invalid_argument);
  std::remove(path.c_str());
  lspi::RecordFile extra;
  extra.put_text("theta", "collides");
  EXPECT_THROW(lspi::save(*agent, path, extra), std::invalid_argument);
  EXPECT_THROW(lspi::save(*agent, "/nonexistent-dir/x.lspi"), std::invalid_argument);
}

// A band of columns of a matrix record, read back from the file (row-major on disk): the same
// values as the whole matrix's columns; a band that does not fit is refused, naming the record.
TEST(RecordFile, MatrixIntoWritesAnyBandOfColumns) {
  const lspi::Matrix m = lspi::Matrix::Random(70, 150);
  lspi::RecordFile records;
  records.put_matrix("M", m);
  const std::string path = temp_path("band.lspi");
  records.write(path);
  const lspi::RecordFile read = lspi::RecordFile::read(path);
  std::remove(path.c_str());
  EXPECT_EQ(read.matrix("M"), m);
  lspi::Matrix band(70, 64);
  read.matrix_into("M", band, 80);
  EXPECT_EQ(band, m.middleCols(80, 64));
  lspi::Matrix last(70, 6);
  read.matrix_into("M", last, 144);
  EXPECT_EQ(last, m.rightCols(6));
  EXPECT_THROW(read.matrix_into("M", last, 145), std::invalid_argument);  // one column past the end
  EXPECT_THROW(read.matrix_into("M", last, -1), std::invalid_argument);
  lspi::Matrix rows(69, 6);
  EXPECT_THROW(read.matrix_into("M", rows, 0), std::invalid_argument);
}

}  // namespace

namespace {
TEST(Checkpoint, AKilledRunResumesFromItsLastCheckpointExactly) {
  lspi_test::PointMass env;
  const lspi::ExplorationSchedule schedule(0.9, 0.1, 30);
  auto whole = make("aolspi", lspi::Solver::ShermanMorrison);
  lspi::learn(*whole, env, 7, 30, schedule);
  const std::string path = temp_path("checkpoint.lspi");
  auto killed = make("aolspi", lspi::Solver::ShermanMorrison);
  lspi::learn(*killed, env, 5, 30, schedule, lspi::Checkpoint{path, 2});  // "killed" after trial 5
  auto resumed = lspi::load(path);  // the checkpoint of trial 5 (the last trial of that call)
  EXPECT_EQ(resumed->steps(), killed->steps());
  EXPECT_EQ(lspi::checkpoint_trials(path), 5);
  lspi::learn(*resumed, env, 2, 30, schedule, lspi::Checkpoint{path, 1, 5});
  EXPECT_EQ(lspi::checkpoint_trials(path), 7);
  EXPECT_EQ(resumed->td().theta(), whole->td().theta());
  EXPECT_THROW(lspi::learn(*resumed, env, 1, 30, schedule, lspi::Checkpoint{path, 0}), std::invalid_argument);
  EXPECT_THROW(lspi::learn(*resumed, env, 1, 30, schedule, lspi::Checkpoint{"", 1}), std::invalid_argument);
  // A path that cannot be written is refused before anything is learnt.
  const long long steps = resumed->steps();
  EXPECT_THROW(lspi::learn(*resumed, env, 3, 30, schedule, lspi::Checkpoint{"/nonexistent-dir/c.lspi", 1}),
               std::invalid_argument);
  EXPECT_EQ(resumed->steps(), steps);
  std::remove(path.c_str());
}
}  // namespace
