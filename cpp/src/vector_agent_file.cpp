#include "lspi/vector_agent_file.hpp"

#include <limits>

namespace lspi {

namespace {
const char* basis_name(ActionBasisKind kind) { return kind == ActionBasisKind::Tensor ? "tensor" : "total_degree"; }

VectorActions actions_from(const RecordFile& f) {
  const std::string kind = f.text("actions.kind");
  if (kind != "chebyshev_box") throw_invalid("actions.kind", "'chebyshev_box' for a vector-action agent, got '" + kind + "'");
  const std::string basis = f.text("actions.basis");
  if (basis != "tensor" && basis != "total_degree") throw_invalid("actions.basis", "'tensor' or 'total_degree'");
  const std::int64_t degree = f.integer("actions.degree");
  if (degree < 0 || degree > kMaxActionBasisDegree) throw_invalid("actions.degree", "a degree in [0, 6]");
  return VectorActions(f.vector("actions.low"), f.vector("actions.high"), static_cast<int>(degree),
                       basis == "tensor" ? ActionBasisKind::Tensor : ActionBasisKind::TotalDegree,
                       f.number("actions.tolerance"));
}

// A saved system of the size the records describe (entries x P): checked before the agent and its
// system are built, so that a small file claiming a huge basis is refused, not allocated.
void require_system_of(const RecordFile& f, const std::string& basis_record, Index block) {
  const auto& records = f.records();
  const auto found = records.find(basis_record);
  if (found == records.end() || found->second.dims.size() != 2) throw_invalid(basis_record, "a matrix record");
  const std::uint64_t n = found->second.dims[0] * static_cast<std::uint64_t>(block);
  const std::string system = f.text("learning.solver") == "sherman-morrison" ? "A.stored" : "A";
  const auto a = records.find(system);
  if (a == records.end() || a->second.dims.size() != 2 || a->second.dims[0] != n || a->second.dims[1] != n)
    throw_invalid(system, "a " + std::to_string(n) + " x " + std::to_string(n) + " matrix");
  for (const char* name : {"b", "theta"}) {
    const auto v = records.find(name);
    if (v == records.end() || v->second.dims.size() != 1 || v->second.dims[0] != n)
      throw_invalid(name, "a vector of " + std::to_string(n) + " entries");
  }
}
}  // namespace

RecordFile vector_agent_records(const VectorOnlineAgent& agent) {
  RecordFile f;
  f.put_text("format", "lspi-agent");
  f.put_text("kind", agent.name());
  f.put_integer("state_dim", agent.state_dim());
  put_learning_records(f, agent.parameters());
  const VectorActions& actions = agent.actions();
  f.put_text("actions.kind", "chebyshev_box");
  f.put_vector("actions.low", actions.low());
  f.put_vector("actions.high", actions.high());
  f.put_integer("actions.degree", actions.basis().degree());
  f.put_text("actions.basis", basis_name(actions.basis().kind()));
  f.put("actions.tolerance", actions.tolerance());
  if (const auto* olspi = dynamic_cast<const VectorOlspi*>(&agent)) {
    f.put_matrix("basis.centers", ConstMatrixRef(olspi->basis().centers()));
    f.put_vector("basis.sigma", ConstVectorRef(olspi->basis().kernel().sigma()));
  } else {
    const auto& aolspi = dynamic_cast<const VectorAolspi&>(agent);
    f.put_vector("kernel.sigma", ConstVectorRef(aolspi.sigma()));
    put_dictionary_records(f, aolspi.dictionary_parameters());
    f.put_matrix("dictionary.points", Matrix(aolspi.dictionary().points()));
  }
  f.put_integer("steps", agent.steps());
  const Rng::State rng = agent.rng().state();
  f.put_words("rng_state", {rng.s[0], rng.s[1], rng.s[2], rng.s[3]});
  const TdSystem& td = agent.td();
  f.put_vector("b", Vector(td.b()));
  f.put_vector("theta", Vector(td.theta()));
  if (agent.parameters().solver == Solver::ShermanMorrison) {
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

void save(const VectorOnlineAgent& agent, const std::string& path, const RecordFile& extra) {
  RecordFile all = vector_agent_records(agent);
  for (const auto& [name, record] : extra.records()) {
    if (all.has(name)) throw_invalid("extra", "record names that the agent does not use, got '" + name + "'");
    if (record.type != RecordFile::Type::Text) throw_invalid("extra", "text records only, got '" + name + "'");
    all.put_text(name, record.text);
  }
  all.write(path);
}

std::unique_ptr<VectorOnlineAgent> vector_agent_from_records(const RecordFile& f) {
  if (f.text("format") != "lspi-agent") throw_invalid("format", "'lspi-agent'");
  const std::string kind = f.text("kind");
  if (kind != "olspi" && kind != "aolspi") throw_invalid("kind", "'olspi' or 'aolspi', got '" + kind + "'");
  const std::int64_t state_dim = f.integer("state_dim");
  if (state_dim < 1 || state_dim > (1 << 20)) throw_invalid("state_dim", "a state dimension in [1, 2^20]");
  const LearningParameters p = learning_from_records(f);
  const VectorActions actions = actions_from(f);
  require_system_of(f, kind == "olspi" ? "basis.centers" : "dictionary.points", actions.basis_size());
  std::unique_ptr<VectorOnlineAgent> agent;
  if (kind == "olspi") {
    agent = std::make_unique<VectorOlspi>(RbfFeatures(f.matrix("basis.centers"), f.vector("basis.sigma")), actions, p);
  } else {
    auto aolspi = std::make_unique<VectorAolspi>(static_cast<Index>(state_dim), actions, f.vector("kernel.sigma"), p,
                                                 dictionary_from_records(f));
    aolspi->restore_dictionary(f.matrix("dictionary.points"));
    agent = std::move(aolspi);
  }
  if (agent->state_dim() != state_dim) throw_invalid("state_dim", "the dimension of the saved basis");
  const std::int64_t steps = f.integer("steps");
  if (p.solver == Solver::ShermanMorrison) {
    const std::int64_t pending = f.integer("sm.pending");
    if (pending != 0 && pending != 1) throw_invalid("sm.pending", "0 or 1");
    agent->restore_raw_system(f.matrix("A.stored"), f.vector("b"), f.vector("theta"), steps, f.vector("A.diagonal"),
                              f.vector("sm.z"), f.vector("sm.w"), f.number("sm.d"), pending == 1);
  } else {
    agent->restore_system(f.matrix("A"), f.vector("b"), f.vector("theta"), steps);
  }
  const auto words = f.words("rng_state");
  if (words.size() != 4) throw_invalid("rng_state", "four 64-bit words");
  agent->rng().set_state(Rng::State{{words[0], words[1], words[2], words[3]}});
  return agent;
}

std::unique_ptr<VectorOnlineAgent> load_vector_agent(const std::string& path, RecordFile* all) {
  RecordFile f = RecordFile::read(path);
  std::unique_ptr<VectorOnlineAgent> agent;
  try {
    agent = vector_agent_from_records(f);
  } catch (const InvalidArgument& error) {  // as lspi::load words it
    throw InvalidArgument("path: '" + path + "' is not a valid lspi file (" + error.what() + ")");
  } catch (const std::bad_alloc&) {
    throw InvalidArgument("path: '" + path + "' is not a valid lspi file (the agent it describes does not fit in memory)");
  }
  if (all != nullptr) *all = std::move(f);
  return agent;
}

}  // namespace lspi
