#include "lspi/agent_file.hpp"
#include "lspi/sparse_agents.hpp"
#include "lspi/continuous_oklspi.hpp"

#include "huge_pages.hpp"
#include "lspi/compact_kernel.hpp"
#include "utf8.hpp"

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <new>

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

namespace lspi {

namespace {

constexpr char kMagic[8] = {'L', 'S', 'P', 'I', 'F', 'I', 'L', 'E'};
constexpr std::size_t kMaxName = 4096;
constexpr std::uint64_t kMaxRecords = 1u << 20;

[[noreturn]] void bad_file(const std::string& path, const std::string& why) {
  throw InvalidArgument("path: '" + path + "' is not a valid lspi file (" + why + ")");
}

// ---------------------------------------------------------------- little-endian byte encoding
void put_u64(std::string& out, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}
void put_u32(std::string& out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}
void put_u16(std::string& out, std::uint16_t v) {
  out.push_back(static_cast<char>(v & 0xFF));
  out.push_back(static_cast<char>(v >> 8));
}
bool little_endian() noexcept;

// 8-byte values, little-endian (a copy on a little-endian host).
template <typename T>
void put_values(std::string& out, const std::vector<T>& values) {
  static_assert(sizeof(T) == 8, "8-byte values");
  if (little_endian()) {
    out.append(reinterpret_cast<const char*>(values.data()), values.size() * 8);
    return;
  }
  for (const T& x : values) {
    std::uint64_t u;
    std::memcpy(&u, &x, 8);
    put_u64(out, u);
  }
}

class Reader {
 public:
  Reader(const unsigned char* bytes, std::size_t end, const std::string& path) : bytes_(bytes), end_(end), path_(path) {}
  std::uint64_t u(int width) {
    need(static_cast<std::uint64_t>(width));
    std::uint64_t v = 0;
    for (int i = 0; i < width; ++i) v |= static_cast<std::uint64_t>(bytes_[pos_ + static_cast<std::size_t>(i)]) << (8 * i);
    pos_ += static_cast<std::size_t>(width);
    return v;
  }
  // n 8-byte little-endian values into `out` (a copy on a little-endian host).
  template <typename T>
  void values(T* out, std::size_t n) {
    static_assert(sizeof(T) == 8, "8-byte values");
    need(static_cast<std::uint64_t>(n) * 8);
    if (n == 0) return;  // `out` may be null then (an empty vector's data())
    if (little_endian()) {
      std::memcpy(out, bytes_ + pos_, n * 8);
      pos_ += n * 8;
      return;
    }
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint64_t v = u(8);
      std::memcpy(&out[i], &v, 8);
    }
  }
  // Where the next n bytes are, skipped over (a view: the caller keeps the bytes alive).
  const unsigned char* skip(std::uint64_t n) {
    need(n);
    const unsigned char* at = bytes_ + pos_;
    pos_ += static_cast<std::size_t>(n);
    return at;
  }
  std::string take(std::uint64_t n) {
    const unsigned char* at = skip(n);
    return std::string(reinterpret_cast<const char*>(at), static_cast<std::size_t>(n));
  }
  void need(std::uint64_t n) const {
    if (n > end_ - pos_) bad_file(path_, "truncated: a record runs past the end of the file");
  }
  std::size_t remaining() const noexcept { return end_ - pos_; }

 private:
  const unsigned char* bytes_;
  std::size_t end_, pos_ = 0;
  const std::string& path_;
};

// The little-endian float64 at `at` (any alignment).
inline double load_double(const unsigned char* at) noexcept {
  std::uint64_t v;
  if (little_endian()) {
    std::memcpy(&v, at, 8);
  } else {
    v = 0;
    for (int i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(at[i]) << (8 * i);
  }
  double x;
  std::memcpy(&x, &v, 8);
  return x;
}

// The values of a float64 record, wherever they are kept.
std::vector<double> real_values(const RecordFile::Record& r) {
  if (r.payload == nullptr) return r.reals;
  std::size_t n = 1;
  for (const std::uint64_t d : r.dims) n *= static_cast<std::size_t>(d);
  std::vector<double> values(n);
  for (std::size_t i = 0; i < n; ++i) values[i] = load_double(r.payload + 8 * i);
  return values;
}

// `size` bytes of uninitialised memory for a file's contents: no zero-filling pass (the read
// writes every byte), and for a large file anonymous memory the kernel may back with huge pages,
// so that the first touch of each page (a page fault) comes 512 times less often.
std::shared_ptr<unsigned char> file_buffer(std::size_t size) {
  constexpr std::size_t kLarge = std::size_t{4} << 20;
#if defined(MAP_ANONYMOUS)
  if (size >= kLarge) {
    void* at = mmap(nullptr, size, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (at != MAP_FAILED) {
      advise_huge_pages(at, size);
      return std::shared_ptr<unsigned char>(static_cast<unsigned char*>(at),
                                            [size](unsigned char* p) { munmap(p, size); });
    }
  }
#endif
  return std::shared_ptr<unsigned char>(new unsigned char[size > 0 ? size : 1], std::default_delete<unsigned char[]>());
}


void require_plain_path(const std::string& path) {
  if (path.empty() || path.find('\0') != std::string::npos)
    throw InvalidArgument("path: expected a file name (not empty, without NUL bytes)");
}

bool little_endian() noexcept {
  const std::uint16_t probe = 1;
  unsigned char first;
  std::memcpy(&first, &probe, 1);
  return first == 1;
}

}  // namespace

// --------------------------------------------------------------------------------- RecordFile
void RecordFile::put(const std::string& name, double value) {
  Record r;
  r.type = Type::Float64;
  r.reals = {value};
  records_[name] = std::move(r);
}
void RecordFile::put_integer(const std::string& name, std::int64_t value) {
  Record r;
  r.type = Type::Int64;
  r.integers = {value};
  records_[name] = std::move(r);
}
void RecordFile::put_vector(const std::string& name, ConstVectorRef values) {
  Record r;
  r.type = Type::Float64;
  r.dims = {static_cast<std::uint64_t>(values.size())};
  r.reals.assign(values.data(), values.data() + values.size());
  records_[name] = std::move(r);
}
void RecordFile::put_matrix(const std::string& name, ConstMatrixRef values) {
  Record r;
  r.type = Type::Float64;
  r.dims = {static_cast<std::uint64_t>(values.rows()), static_cast<std::uint64_t>(values.cols())};
  r.reals.resize(static_cast<std::size_t>(values.size()));
  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  Eigen::Map<RowMajor>(r.reals.data(), values.rows(), values.cols()) = values;
  records_[name] = std::move(r);
}
void RecordFile::put_words(const std::string& name, const std::vector<std::uint64_t>& words) {
  Record r;
  r.type = Type::UInt64;
  r.dims = {static_cast<std::uint64_t>(words.size())};
  r.words = words;
  records_[name] = std::move(r);
}
void RecordFile::put_text(const std::string& name, const std::string& text) {
  Record r;
  r.type = Type::Text;
  r.dims = {static_cast<std::uint64_t>(text.size())};
  r.text = text;
  records_[name] = std::move(r);
}

const RecordFile::Record& RecordFile::find(const std::string& name, Type type, std::size_t rank) const {
  const auto found = records_.find(name);
  if (found == records_.end()) throw_invalid(name, "a record of this name (the file has none)");
  if (found->second.type != type || found->second.dims.size() != rank) {
    static const char* const kTypes[] = {"?", "float64", "int64", "uint64", "text"};
    throw_invalid(name, std::string("a ") + kTypes[static_cast<int>(type)] + " record of rank " + std::to_string(rank) +
                            ", got " + kTypes[static_cast<int>(found->second.type)] + " of rank " +
                            std::to_string(found->second.dims.size()));
  }
  return found->second;
}

double RecordFile::number(const std::string& name) const { return find(name, Type::Float64, 0).reals.front(); }
std::int64_t RecordFile::integer(const std::string& name) const { return find(name, Type::Int64, 0).integers.front(); }
Vector RecordFile::vector(const std::string& name) const {
  const Record& r = find(name, Type::Float64, 1);
  return Eigen::Map<const Vector>(r.reals.data(), static_cast<Index>(r.reals.size()));
}
Matrix RecordFile::matrix(const std::string& name) const {
  const Record& r = find(name, Type::Float64, 2);
  Matrix m(static_cast<Index>(r.dims[0]), static_cast<Index>(r.dims[1]));
  matrix_into(name, m);
  return m;
}

void RecordFile::matrix_into(const std::string& name, MatrixRef out, Index first_column) const {
  const Record& r = find(name, Type::Float64, 2);
  const auto rows = static_cast<Index>(r.dims[0]), cols = static_cast<Index>(r.dims[1]);
  if (first_column < 0 || out.rows() != rows || out.cols() > cols - first_column)
    throw_invalid(name, "columns " + std::to_string(first_column) + " to " +
                            std::to_string(first_column + out.cols() - 1) + " of a matrix of " +
                            std::to_string(out.rows()) + " rows, got " + std::to_string(rows) + " x " +
                            std::to_string(cols));
  // Row-major on disk, column-major in memory: transposed in tiles, so that both sides are read and
  // written in cache lines (an element-wise copy strides through memory: 3x slower at n = 3000).
  // Each tile's rows are first copied (contiguous runs, any alignment) into an aligned local tile.
  constexpr Index kTile = 64;
  alignas(64) double tile[kTile][kTile];
  const bool native = little_endian();
  const Index out_cols = out.cols();
  for (Index i = 0; i < rows; i += kTile)
    for (Index j = 0; j < out_cols; j += kTile) {
      const Index tile_rows = std::min(kTile, rows - i), tile_cols = std::min(kTile, out_cols - j);
      for (Index k = 0; k < tile_rows; ++k) {
        const auto first = static_cast<std::size_t>((i + k) * cols + first_column + j);
        if (r.payload == nullptr) {
          std::memcpy(tile[k], r.reals.data() + first, static_cast<std::size_t>(tile_cols) * sizeof(double));
        } else if (native) {
          std::memcpy(tile[k], r.payload + 8 * first, static_cast<std::size_t>(tile_cols) * sizeof(double));
        } else {
          for (Index c = 0; c < tile_cols; ++c) tile[k][c] = load_double(r.payload + 8 * (first + static_cast<std::size_t>(c)));
        }
      }
      for (Index c = 0; c < tile_cols; ++c)
        for (Index k = 0; k < tile_rows; ++k) out(i + k, j + c) = tile[k][c];
    }
}

std::vector<std::uint64_t> RecordFile::words(const std::string& name) const { return find(name, Type::UInt64, 1).words; }
std::string RecordFile::text(const std::string& name) const { return find(name, Type::Text, 1).text; }

void RecordFile::write(const std::string& path) const {
  std::string out(kMagic, sizeof kMagic);
  put_u32(out, kFileMajorVersion);
  put_u32(out, kFileMinorVersion);
  put_u64(out, records_.size());
  for (const auto& [name, r] : records_) {
    if (name.empty() || name.size() > kMaxName) throw_invalid("name", "record names of 1 to 4096 bytes");
    put_u16(out, static_cast<std::uint16_t>(name.size()));
    out += name;
    out.push_back(static_cast<char>(r.type));
    out.push_back(static_cast<char>(r.dims.size()));
    for (const std::uint64_t d : r.dims) put_u64(out, d);
    switch (r.type) {
      case Type::Float64:
        if (r.payload != nullptr) {
          std::size_t n = 1;
          for (const std::uint64_t d : r.dims) n *= static_cast<std::size_t>(d);
          out.append(reinterpret_cast<const char*>(r.payload), n * 8);
        } else {
          put_values(out, r.reals);
        }
        break;
      case Type::Int64: put_values(out, r.integers); break;
      case Type::UInt64: put_values(out, r.words); break;
      case Type::Text: out += r.text; break;
    }
  }
  put_u32(out, crc32(reinterpret_cast<const unsigned char*>(out.data()), out.size()));
  require_plain_path(path);
  // A temporary file of a unique name beside the target (mkstemp), written, flushed to disk and
  // renamed over it: a reader sees the old file or the new one, never a part; a failed write
  // leaves the old file as it was; concurrent writers do not step on each other's temporaries.
  std::string tmp = path + ".XXXXXX";
  const int fd = ::mkstemp(tmp.data());
  if (fd < 0) throw InvalidArgument("path: '" + path + "' cannot be written (" + std::strerror(errno) + ")");
  auto fail = [&](const std::string& what) {
    const std::string reason = std::strerror(errno);
    ::close(fd);
    std::remove(tmp.c_str());
    throw InvalidArgument("path: '" + path + "' cannot be written (" + what + ": " + reason + ")");
  };
  struct stat existing {};
  const mode_t mode = ::stat(path.c_str(), &existing) == 0 ? (existing.st_mode & 07777) : 0644;
  if (::fchmod(fd, mode) != 0) fail("permissions");
  std::size_t written = 0;
  while (written < out.size()) {
    const ssize_t n = ::write(fd, out.data() + written, out.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail("write");
    }
    written += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) fail("fsync");
  if (::close(fd) != 0) {
    const std::string reason = std::strerror(errno);
    std::remove(tmp.c_str());
    throw InvalidArgument("path: '" + path + "' cannot be written (close: " + reason + ")");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string reason = std::strerror(errno);
    std::remove(tmp.c_str());
    throw InvalidArgument("path: '" + path + "' cannot be written (rename: " + reason + ")");
  }
}

RecordFile RecordFile::read(const std::string& path) {
  require_plain_path(path);
  std::error_code error;
  if (std::filesystem::is_directory(path, error)) throw InvalidArgument("path: '" + path + "' is a directory");
  // Only a regular file: a FIFO would block until a writer comes, a device never ends. Opened
  // without blocking, checked on the descriptor (no window for the path to change in between),
  // then read in blocking mode.
  const int fd = open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) throw InvalidArgument("path: '" + path + "' cannot be opened (" + std::strerror(errno) + ")");
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(fdopen(fd, "rb"), &std::fclose);
  if (!file) {
    close(fd);
    throw InvalidArgument("path: '" + path + "' cannot be opened (" + std::strerror(errno) + ")");
  }
  struct stat info {};
  if (fstat(fd, &info) != 0 || info.st_size < 0)
    throw InvalidArgument("path: '" + path + "' cannot be read (" + std::strerror(errno) + ")");
  if (!S_ISREG(info.st_mode)) throw InvalidArgument("path: '" + path + "' is not a regular file");
  fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) & ~O_NONBLOCK);
  const auto length = static_cast<std::size_t>(info.st_size);
  // The header first: a large file of something else is refused before it is read whole.
  char magic[sizeof kMagic];
  if (length < sizeof kMagic + 4 + 4 + 8 + 4 || std::fread(magic, 1, sizeof magic, file.get()) != sizeof magic ||
      std::memcmp(magic, kMagic, sizeof kMagic) != 0)
    bad_file(path, "no LSPIFILE header");
  std::rewind(file.get());
  std::shared_ptr<unsigned char> buffer;
  try {
    buffer = file_buffer(length);
  } catch (const std::bad_alloc&) {
    bad_file(path, "a file of " + std::to_string(length) + " bytes does not fit in memory");
  }
  // One more byte asked for than fstat reported: a file that grew since is refused, not cut.
  unsigned char probe;
  if (std::fread(buffer.get(), 1, length, file.get()) != length || std::fread(&probe, 1, 1, file.get()) != 0)
    throw InvalidArgument("path: '" + path + "' cannot be read (it changed while it was read, or a read failed)");
  const unsigned char* bytes = buffer.get();
  if (length < sizeof kMagic + 4 + 4 + 8 + 4 || std::memcmp(bytes, kMagic, sizeof kMagic) != 0)
    bad_file(path, "no LSPIFILE header");
  const std::size_t body = length - 4;
  std::uint32_t stored_crc = 0;
  for (int i = 0; i < 4; ++i) stored_crc |= static_cast<std::uint32_t>(bytes[body + static_cast<std::size_t>(i)]) << (8 * i);
  if (crc32(bytes, body) != stored_crc) bad_file(path, "the CRC-32 does not match: the file was truncated or changed");
  Reader in(bytes, body, path);
  const std::shared_ptr<const unsigned char> kept(buffer);
  in.take(sizeof kMagic);
  const auto major = static_cast<std::uint32_t>(in.u(4));
  in.u(4);  // minor: records this reader does not know are ignored
  if (major != kFileMajorVersion)
    bad_file(path, "format version " + std::to_string(major) + ", this library reads version " +
                       std::to_string(kFileMajorVersion));
  const std::uint64_t count = in.u(8);
  if (count > kMaxRecords) bad_file(path, "too many records");
  RecordFile result;
  for (std::uint64_t k = 0; k < count; ++k) {
    const auto name_length = static_cast<std::size_t>(in.u(2));
    if (name_length == 0 || name_length > kMaxName) bad_file(path, "a record name of 0 or more than 4096 bytes");
    std::string name = in.take(name_length);
    if (!valid_utf8(name)) bad_file(path, "a record name that is not UTF-8");
    Record r;
    const auto type = static_cast<std::uint8_t>(in.u(1));
    if (type < 1 || type > 4) bad_file(path, "record '" + name + "' has an unknown type " + std::to_string(type));
    r.type = static_cast<Type>(type);
    const auto rank = static_cast<std::size_t>(in.u(1));
    if (rank > 2 || (r.type == Type::Text && rank != 1)) bad_file(path, "record '" + name + "' has a bad rank");
    std::uint64_t count_values = 1;
    for (std::size_t d = 0; d < rank; ++d) {
      const std::uint64_t dim = in.u(8);
      if (dim != 0 && count_values > std::numeric_limits<std::uint64_t>::max() / dim)
        bad_file(path, "record '" + name + "' has impossible sizes");
      count_values *= dim;
      r.dims.push_back(dim);
    }
    if (rank == 2 && (r.dims[0] > static_cast<std::uint64_t>(std::numeric_limits<Index>::max()) ||
                      r.dims[1] > static_cast<std::uint64_t>(std::numeric_limits<Index>::max())))
      bad_file(path, "record '" + name + "' has impossible sizes");
    const std::uint64_t width = r.type == Type::Text ? 1 : 8;
    if (count_values > in.remaining() / width) bad_file(path, "truncated: record '" + name + "' runs past the end");
    const auto n = static_cast<std::size_t>(count_values);
    switch (r.type) {
      case Type::Float64:
        if (rank == 2) {  // a view: matrix() decodes it where the caller wants it
          r.file_bytes = kept;
          r.payload = in.skip(count_values * 8);
        } else {
          r.reals.resize(n);
          in.values(r.reals.data(), n);
        }
        break;
      case Type::Int64:
        r.integers.resize(n);
        in.values(r.integers.data(), n);
        break;
      case Type::UInt64:
        r.words.resize(n);
        in.values(r.words.data(), n);
        break;
      case Type::Text:
        r.text = in.take(n);
        if (!valid_utf8(r.text)) bad_file(path, "record '" + name + "' is text that is not UTF-8");
        break;
    }
    if (!result.records_.emplace(std::move(name), std::move(r)).second) bad_file(path, "a record name appears twice");
  }
  if (in.remaining() != 0) bad_file(path, "bytes after the last record");
  return result;
}

// ------------------------------------------------------------------------- agents <-> records
void put_learning_records(RecordFile& f, const LearningParameters& p) {
  f.put("learning.gamma", p.gamma);
  f.put("learning.beta", p.beta);
  f.put_integer("learning.k_theta", p.k_theta);
  f.put_words("learning.seed", {p.seed});
  f.put_text("learning.solver", solver_name(p.solver));
  f.put_integer("learning.zero_start", p.zero_start ? 1 : 0);
}

void put_dictionary_records(RecordFile& f, const DictionaryParameters& d) {
  // Written only for a compact kernel, so that the files of the paper's Gaussian stay as they were.
  if (d.kernel != "gaussian") {
    f.put_text("kernel.kind", d.kernel);
    f.put("kernel.radius", d.kernel_radius);
  }
  f.put_text("dictionary.rule", d.rule);
  f.put("dictionary.threshold", d.threshold);
  f.put("dictionary.trust_radius", d.trust_radius);
}

RecordFile configuration_records(const OnlineAgent& agent) {
  RecordFile f;
  f.put_text("format", "lspi-agent");
  f.put_text("kind", agent.name());
  f.put_integer("state_dim", agent.state_dim());
  put_learning_records(f, agent.parameters());
  const ActionSpace& actions = agent.actions();
  if (const auto* discrete = dynamic_cast<const DiscreteActions*>(&actions)) {
    f.put_text("actions.kind", "discrete");
    f.put_vector("actions.values", Eigen::Map<const Vector>(discrete->values().data(), static_cast<Index>(discrete->values().size())));
  } else {
    const auto& chebyshev = dynamic_cast<const ChebyshevActions&>(actions);
    f.put_text("actions.kind", "chebyshev");
    f.put_vector("actions.range", Vector((Vector(2) << chebyshev.low(), chebyshev.high()).finished()));
    f.put_integer("actions.degree", chebyshev.degree());
  }
  if (const auto* olspi = dynamic_cast<const Olspi*>(&agent)) {
    f.put_matrix("basis.centers", ConstMatrixRef(olspi->basis().centers()));
    f.put_vector("basis.sigma", ConstVectorRef(olspi->basis().kernel().sigma()));
  } else {
    const auto* dense = dynamic_cast<const KernelAgent*>(&agent);
    const auto* sparse = dense == nullptr ? &dynamic_cast<const SparseKernelAgent&>(agent) : nullptr;
    f.put_vector("kernel.sigma", ConstVectorRef(dense != nullptr ? dense->sigma() : sparse->sigma()));
    const DictionaryParameters& d = dense != nullptr ? dense->dictionary_parameters() : sparse->dictionary_parameters();
    // Written only for the sparse system, so that the dense agents' files stay as they were.
    if (sparse != nullptr) {
      f.put_text("system.kind", "sparse");
      const ThetaOptions& t = sparse->theta_options();
      if (t.solver != ThetaSolver::Exact) {  // written only for the options beside the paper's solve
        f.put_text("system.theta_solver", theta_solver_name(t.solver));
        f.put("system.theta_tolerance", t.tolerance);
        f.put_integer("system.theta_max_iterations", t.max_iterations);
        f.put_integer("system.ilstd_updates", t.updates);
      }
    }
    put_dictionary_records(f, d);
  }
  return f;
}

RecordFile agent_records(const OnlineAgent& agent) {
  RecordFile f = configuration_records(agent);
  const LearningParameters& p = agent.parameters();
  if (const auto* kernel_agent = dynamic_cast<const KernelAgent*>(&agent))
    f.put_matrix("dictionary.points", Matrix(kernel_agent->dictionary().points()));
  f.put_integer("steps", agent.steps());
  const Rng::State rng = agent.rng().state();
  f.put_words("rng_state", {rng.s[0], rng.s[1], rng.s[2], rng.s[3]});
  if (const auto* sparse = dynamic_cast<const SparseKernelAgent*>(&agent)) {
    // The sparse system: A's blocks in storage order (so that a loaded agent continues bit for bit),
    // each a row of P x P values, with their row and column entries.
    const SparseTdSystem& system = sparse->system();
    f.put_matrix("dictionary.points", Matrix(sparse->dictionary().points()));
    const Index p = system.block_size(), blocks = system.blocks();
    f.put_words("A.block_rows", std::vector<std::uint64_t>(system.block_rows().begin(), system.block_rows().end()));
    f.put_words("A.block_cols", std::vector<std::uint64_t>(system.block_cols().begin(), system.block_cols().end()));
    f.put_matrix("A.blocks", Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
                                 system.block_values(), blocks, p * p));
    f.put_vector("b", Vector(system.b()));
    f.put_vector("theta", Vector(system.theta()));
    return f;
  }
  const TdSystem& td = agent.td();
  f.put_vector("b", Vector(td.b()));
  f.put_vector("theta", Vector(td.theta()));
  if (p.solver == Solver::ShermanMorrison) {
    f.put_matrix("A.stored", td.stored());
    f.put_vector("A.diagonal", td.diagonal_of_A());
    f.put_vector("sm.z", td.pending_z());
    f.put_vector("sm.w", td.pending_w());
    f.put("sm.d", td.pending_d());
    f.put_integer("sm.pending", td.pending() ? 1 : 0);
  } else {
    f.put_matrix("A", td.stored());
  }
  return f;
}

bool RecordFile::Record::operator==(const Record& other) const {
  // Bitwise for numbers (a NaN equals itself, -0 differs from 0): "the same file content".
  if (type != other.type || dims != other.dims || integers != other.integers || words != other.words ||
      text != other.text)
    return false;
  if (payload == nullptr && other.payload == nullptr)  // in memory, both: no copies
    return reals.size() == other.reals.size() &&
           (reals.empty() || std::memcmp(reals.data(), other.reals.data(), reals.size() * sizeof(double)) == 0);
  const std::vector<double> mine = real_values(*this), theirs = real_values(other);
  return mine.size() == theirs.size() &&
         (mine.empty() || std::memcmp(mine.data(), theirs.data(), mine.size() * sizeof(double)) == 0);
}

bool same_configuration(const OnlineAgent& a, const OnlineAgent& b) {
  return configuration_records(a).records() == configuration_records(b).records();
}

void save(const OnlineAgent& agent, const std::string& path, const RecordFile& extra) {
  RecordFile f = agent_records(agent);
  for (const auto& [name, record] : extra.records()) {
    if (f.has(name)) throw_invalid("extra", "record names that the agent does not use, got '" + name + "'");
  }
  RecordFile all = f;
  for (const auto& [name, record] : extra.records()) {
    switch (record.type) {
      case RecordFile::Type::Text: all.put_text(name, record.text); break;
      default: throw_invalid("extra", "text records only, got '" + name + "'");
    }
  }
  all.write(path);
}

namespace {
std::unique_ptr<ActionSpace> actions_from(const RecordFile& f) {
  const std::string kind = f.text("actions.kind");
  if (kind == "discrete") {
    const Vector v = f.vector("actions.values");
    return std::make_unique<DiscreteActions>(std::vector<double>(v.data(), v.data() + v.size()));
  }
  if (kind != "chebyshev") throw_invalid("actions.kind", "'discrete' or 'chebyshev', got '" + kind + "'");
  const Vector range = f.vector("actions.range");
  if (range.size() != 2) throw_invalid("actions.range", "two numbers (low, high)");
  const std::int64_t degree = f.integer("actions.degree");
  if (degree < 0 || degree > std::numeric_limits<int>::max()) throw_invalid("actions.degree", "a degree >= 0");
  return std::make_unique<ChebyshevActions>(range[0], range[1], static_cast<int>(degree));
}
}  // namespace

namespace {
bool flag(const RecordFile& f, const std::string& name) {
  const std::int64_t value = f.integer(name);
  if (value != 0 && value != 1) throw_invalid(name, "0 or 1, got " + std::to_string(value));
  return value == 1;
}

// The number of features the records describe, n = N P (OLSPI) or |D| P, checked against the
// saved system before anything is built: a small file that claims a huge basis is refused
// instead of allocating it (the saved A is n x n, and its doubles are in the file).
void require_consistent_sizes(const RecordFile& f, const std::string& kind) {
  const std::string actions = f.text("actions.kind");
  // A vector-action agent's file (`chebyshev_box`, vector_agent_file.hpp) or another unknown kind:
  // named before its sizes are read as a scalar agent's.
  if (actions != "discrete" && actions != "chebyshev")
    throw_invalid("actions.kind", "'discrete' or 'chebyshev' (a file of a vector-action agent, 'chebyshev_box', is "
                                  "read by load_vector_agent), got '" + actions.substr(0, 60) + "'");
  std::uint64_t per_entry = 1;  // OKLSPI: one feature per entry
  if (kind != "oklspi") {
    if (actions == "discrete") per_entry = f.vector("actions.values").size();
    else per_entry = static_cast<std::uint64_t>(std::max<std::int64_t>(f.integer("actions.degree"), 0)) + 1;
  }
  const std::string basis = kind == "olspi" ? "basis.centers" : "dictionary.points";
  const auto& records = f.records();
  const auto found = records.find(basis);
  if (found == records.end() || found->second.dims.size() != 2) throw_invalid(basis, "a matrix record of this name");
  const std::uint64_t entries = found->second.dims[0];
  const std::uint64_t n = entries * per_entry;  // both are bounded by the file's length
  if (f.has("system.kind")) {  // the sparse system: blocks of P x P values, at least the diagonal ones
    const auto a = records.find("A.blocks");
    if (a == records.end() || a->second.dims.size() != 2 || a->second.dims[1] != per_entry * per_entry ||
        a->second.dims[0] < entries)
      throw_invalid("A.blocks", "a matrix of at least " + std::to_string(entries) + " blocks (rows) of " +
                                    std::to_string(per_entry * per_entry) + " values");
  } else {
    const std::string system = f.text("learning.solver") == "sherman-morrison" ? "A.stored" : "A";
    const auto a = records.find(system);
    if (a == records.end() || a->second.dims.size() != 2 || a->second.dims[0] != n || a->second.dims[1] != n)
      throw_invalid(system, "a " + std::to_string(n) + " x " + std::to_string(n) + " matrix (" + std::to_string(entries) +
                                " basis functions x " + std::to_string(per_entry) + " action terms)");
  }
  for (const char* name : {"b", "theta"}) {
    const auto v = records.find(name);
    if (v == records.end() || v->second.dims.size() != 1 || v->second.dims[0] != n)
      throw_invalid(name, "a vector of " + std::to_string(n) + " entries");
  }
}
}  // namespace

LearningParameters learning_from_records(const RecordFile& f) {
  LearningParameters p;
  p.gamma = f.number("learning.gamma");
  p.beta = f.number("learning.beta");
  const std::int64_t k_theta = f.integer("learning.k_theta");
  if (k_theta < 1 || k_theta > std::numeric_limits<int>::max()) throw_invalid("learning.k_theta", "an interval >= 1");
  p.k_theta = static_cast<int>(k_theta);
  const auto seed = f.words("learning.seed");
  if (seed.size() != 1) throw_invalid("learning.seed", "one seed");
  p.seed = seed[0];
  p.solver = solver_from_name(f.text("learning.solver"));
  p.zero_start = flag(f, "learning.zero_start");
  return p;
}

DictionaryParameters dictionary_from_records(const RecordFile& f) {
  DictionaryParameters d{f.text("dictionary.rule"), f.number("dictionary.threshold"),
                         f.number("dictionary.trust_radius")};
  if (f.has("kernel.kind")) {  // absent: the Gaussian (34), as every file before these records
    d.kernel = f.text("kernel.kind");
    require_kernel_kind(d.kernel, "kernel.kind");
    d.kernel_radius = f.number("kernel.radius");
    require_support_radius(d.kernel_radius, "kernel.radius");
  } else if (f.has("kernel.radius")) {
    // Written only beside kernel.kind: a radius alone is a compact-kernel file that lost its kind,
    // and loading it as the Gaussian would give another agent than the one saved.
    throw_invalid("kernel.radius", "no radius record without a kernel.kind record (a Gaussian agent's file has "
                                   "neither)");
  }
  return d;
}

std::unique_ptr<OnlineAgent> agent_from_records(const RecordFile& f) {
  if (f.text("format") != "lspi-agent") throw_invalid("format", "'lspi-agent'");
  const std::string kind = f.text("kind");
  if (kind != "olspi" && kind != "oklspi" && kind != "aolspi")
    throw_invalid("kind", "'olspi', 'oklspi' or 'aolspi', got '" + kind + "'");
  require_consistent_sizes(f, kind);
  const std::int64_t state_dim = f.integer("state_dim");
  if (state_dim < 1 || state_dim > (1 << 20)) throw_invalid("state_dim", "a state dimension in [1, 2^20]");
  const LearningParameters p = learning_from_records(f);

  std::unique_ptr<OnlineAgent> agent;
  KernelAgent* kernel_agent = nullptr;
  if (kind == "olspi") {
    agent = std::make_unique<Olspi>(RbfFeatures(f.matrix("basis.centers"), f.vector("basis.sigma")), actions_from(f), p);
  } else if (kind == "oklspi" || kind == "aolspi") {
    const DictionaryParameters d = dictionary_from_records(f);
    if (f.has("system.kind")) {
      const std::string system = f.text("system.kind");
      if (system != "sparse") throw_invalid("system.kind", "'sparse' (the dense system writes no such record), got '" +
                                                               system.substr(0, 60) + "'");
      ThetaOptions theta;
      if (f.has("system.theta_solver")) {
        theta.solver = theta_solver_from_name(f.text("system.theta_solver"), "system.theta_solver");
        theta.tolerance = f.number("system.theta_tolerance");
        const auto count = [&f](const char* name) {
          const std::int64_t value = f.integer(name);
          if (value < 1 || value > std::numeric_limits<int>::max()) throw_invalid(name, "a count in [1, 2^31)");
          return static_cast<int>(value);
        };
        theta.max_iterations = count("system.theta_max_iterations");
        theta.updates = count("system.ilstd_updates");
      }
      std::unique_ptr<SparseKernelAgent> k;
      if (kind == "aolspi") {
        k = std::make_unique<SparseAolspi>(static_cast<Index>(state_dim), actions_from(f), f.vector("kernel.sigma"), p, d,
                                           theta);
      } else {
        const auto actions = actions_from(f);
        const auto* discrete = dynamic_cast<const DiscreteActions*>(actions.get());
        if (discrete == nullptr)
          throw_invalid("actions.kind", "'discrete' for OKLSPI with the sparse system (the action interval is dense only)");
        k = std::make_unique<SparseOklspi>(static_cast<Index>(state_dim), *discrete, f.vector("kernel.sigma"), p, d,
                                           theta);
      }
      if (k->state_dim() != state_dim) throw_invalid("state_dim", "the dimension of the saved basis");
      k->restore_dictionary(f.matrix("dictionary.points"));
      const auto rows = f.words("A.block_rows"), cols = f.words("A.block_cols");
      const auto entry = [](std::uint64_t w) {
        return w > static_cast<std::uint64_t>(std::numeric_limits<Index>::max()) ? Index{-1} : static_cast<Index>(w);
      };
      std::vector<Index> r, c;
      for (auto w : rows) r.push_back(entry(w));
      for (auto w : cols) c.push_back(entry(w));
      k->restore_sparse_system(r, c, f.matrix("A.blocks"), f.vector("b"), f.vector("theta"), f.integer("steps"));
      const auto words = f.words("rng_state");
      if (words.size() != 4) throw_invalid("rng_state", "four 64-bit words");
      k->rng().set_state(Rng::State{{words[0], words[1], words[2], words[3]}});
      return k;
    }
    std::unique_ptr<KernelAgent> k;
    if (kind == "aolspi") {
      k = std::make_unique<Aolspi>(static_cast<Index>(state_dim), actions_from(f), f.vector("kernel.sigma"), p, d);
    } else {
      const auto actions = actions_from(f);
      if (const auto* discrete = dynamic_cast<const DiscreteActions*>(actions.get())) {
        k = std::make_unique<Oklspi>(static_cast<Index>(state_dim), *discrete, f.vector("kernel.sigma"), p, d);
      } else {
        // Continuous-action OKLSPI (continuous_oklspi.hpp): its interval is written as the
        // Chebyshev space of degree 0 (the constant action basis of one feature per entry).
        const auto& range = static_cast<const ChebyshevActions&>(*actions);
        if (range.degree() != 0)
          throw_invalid("actions.degree", "0 for OKLSPI over an action interval, got " + std::to_string(range.degree()));
        k = std::make_unique<ContinuousOklspi>(static_cast<Index>(state_dim), range.low(), range.high(),
                                               f.vector("kernel.sigma"), p, d);
      }
    }
    kernel_agent = k.get();
    agent = std::move(k);
  } else {
    throw_invalid("kind", "'olspi', 'oklspi' or 'aolspi', got '" + kind + "'");
  }
  if (agent->state_dim() != state_dim) throw_invalid("state_dim", "the dimension of the saved basis");
  if (kernel_agent != nullptr) kernel_agent->restore_dictionary(f.matrix("dictionary.points"));
  const std::int64_t steps = f.integer("steps");
  // A (or the stored matrix) decoded straight into the new agent's storage: no copy of it on the way.
  if (p.solver == Solver::ShermanMorrison) {
    agent->restore_raw_system_filled([&f](MatrixRef band, Index first) { f.matrix_into("A.stored", band, first); }, f.vector("b"),
                                     f.vector("theta"), steps, f.vector("A.diagonal"), f.vector("sm.z"),
                                     f.vector("sm.w"), f.number("sm.d"), flag(f, "sm.pending"));
  } else {
    agent->restore_system_filled([&f](MatrixRef band, Index first) { f.matrix_into("A", band, first); }, f.vector("b"), f.vector("theta"),
                                 steps);
  }
  const auto words = f.words("rng_state");
  if (words.size() != 4) throw_invalid("rng_state", "four 64-bit words");
  agent->rng().set_state(Rng::State{{words[0], words[1], words[2], words[3]}});
  return agent;
}

std::unique_ptr<OnlineAgent> load(const std::string& path, RecordFile* all) {
  RecordFile f = RecordFile::read(path);
  std::unique_ptr<OnlineAgent> agent;
  try {
    agent = agent_from_records(f);
  } catch (const InvalidArgument& error) {
    bad_file(path, error.what());
  } catch (const std::bad_alloc&) {
    bad_file(path, "the agent it describes does not fit in memory");
  }
  if (all != nullptr) *all = std::move(f);
  return agent;
}

}  // namespace lspi
