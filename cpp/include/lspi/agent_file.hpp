// One policy file for C++ and Python (issue 11): `lspi::save` writes an agent - its configuration,
// dictionary, A (or the Sherman-Morrison raw state), b, theta, step count and random generator -
// and `lspi::load` rebuilds it so that it continues exactly. Python's `save` / `load` call these.
// The layout (docs/file_format.md): a container of named, typed little-endian arrays.
//
//   "LSPIFILE" (8 bytes) | u32 major | u32 minor | u64 record count | records | u32 CRC-32
//   record: u16 name length | name (UTF-8) | u8 type | u8 rank | u64 dims[rank] | payload
//   types: 1 float64, 2 int64, 3 uint64, 4 UTF-8 text (rank 1, dims = byte count)
//
// The CRC-32 (IEEE 802.3, zlib's) covers every byte before it. A reader refuses a newer major
// version and ignores records it does not know (minor versions only add records).
#pragma once

#include "lspi/agents.hpp"
#include "lspi/crc32.hpp"

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace lspi {

inline constexpr std::uint32_t kFileMajorVersion = 1;
inline constexpr std::uint32_t kFileMinorVersion = 0;

// The named arrays of one file, in memory.
class RecordFile {
 public:
  enum class Type : std::uint8_t { Float64 = 1, Int64 = 2, UInt64 = 3, Text = 4 };
  struct Record {
    Type type = Type::Float64;
    std::vector<std::uint64_t> dims;  // rank 0 (a scalar), 1 or 2 (rows, columns; row-major)
    std::vector<double> reals;  // float64 values (but see `payload`)
    // A rank-2 float64 record read from a file keeps its little-endian payload in the bytes read
    // (`file_bytes` keeps them alive) instead of a copy in `reals`: a large matrix is then decoded
    // once, straight into the Matrix that matrix() returns.
    std::shared_ptr<const unsigned char> file_bytes;
    const unsigned char* payload = nullptr;
    std::vector<std::int64_t> integers;
    std::vector<std::uint64_t> words;
    std::string text;
    bool operator==(const Record& other) const;
  };

  void put(const std::string& name, double value);
  void put_integer(const std::string& name, std::int64_t value);
  void put_vector(const std::string& name, ConstVectorRef values);
  void put_matrix(const std::string& name, ConstMatrixRef values);  // rank 2, row-major on disk
  void put_words(const std::string& name, const std::vector<std::uint64_t>& words);
  void put_text(const std::string& name, const std::string& text);

  bool has(const std::string& name) const { return records_.count(name) != 0; }
  // Typed reads; each throws InvalidArgument naming the record if it is missing or of another
  // type or rank.
  double number(const std::string& name) const;
  std::int64_t integer(const std::string& name) const;
  Vector vector(const std::string& name) const;
  Matrix matrix(const std::string& name) const;
  // Columns first_column .. first_column + out.cols() - 1 of matrix() written into `out`, which
  // must have the record's rows and fit inside its columns (InvalidArgument naming it otherwise).
  void matrix_into(const std::string& name, MatrixRef out, Index first_column = 0) const;
  std::vector<std::uint64_t> words(const std::string& name) const;
  std::string text(const std::string& name) const;
  const std::map<std::string, Record>& records() const noexcept { return records_; }

  // Writes the file atomically (a temporary file renamed over `path`): an interrupted write never
  // leaves a half-written file in place of the old one.
  void write(const std::string& path) const;
  // Reads and checks a file (magic, version, sizes against the file's length, CRC-32). Throws
  // InvalidArgument "path: ..." naming the file and what is wrong.
  static RecordFile read(const std::string& path);

 private:
  const Record& find(const std::string& name, Type type, std::size_t rank) const;
  std::map<std::string, Record> records_;
};

// The records of the learning parameters (learning.*) and of the kernel and sparsification
// (kernel.kind, kernel.radius, dictionary.rule, .threshold, .trust_radius; not kernel.sigma),
// written and read once for every agent kind (the vector-action agents too, vector_agent_file.hpp).
// The readers throw InvalidArgument naming the record.
void put_learning_records(RecordFile& f, const LearningParameters& parameters);
void put_dictionary_records(RecordFile& f, const DictionaryParameters& parameters);
LearningParameters learning_from_records(const RecordFile& f);
DictionaryParameters dictionary_from_records(const RecordFile& f);

// Writes `agent` to `path`, with `extra` records besides (e.g. Python's own settings; their
// names must not collide with the agent's).
void save(const OnlineAgent& agent, const std::string& path, const RecordFile& extra = {});
// The records of an agent (what save() writes), for a caller that adds its own.
RecordFile agent_records(const OnlineAgent& agent);
// Only the records that configure the agent (kind, parameters, actions, basis or kernel and
// sparsification; not the dictionary or the learnt state).
RecordFile configuration_records(const OnlineAgent& agent);
// Whether two agents have the same configuration records (bitwise).
bool same_configuration(const OnlineAgent& a, const OnlineAgent& b);
// Rebuilds the agent saved in `path` (Olspi, Oklspi or Aolspi); `all`, if given, receives every
// record of the file (the caller's extra ones included). A file that does not describe a valid
// agent throws InvalidArgument naming the file and the reason.
std::unique_ptr<OnlineAgent> load(const std::string& path, RecordFile* all = nullptr);
// load() from records already read.
std::unique_ptr<OnlineAgent> agent_from_records(const RecordFile& file);


}  // namespace lspi
