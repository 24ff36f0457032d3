// The policy file (agent_file.hpp, docs/file_format.md) for the vector-action agents (issue 14):
// the records of the scalar agents of the same kind (`olspi`, `aolspi`) with the action box and
// basis in place of the scalar action records: `actions.kind` = `chebyshev_box`, `actions.low`,
// `actions.high`, `actions.degree`, `actions.basis`, `actions.tolerance`. A reader of the scalar
// agents (lspi::load) refuses such a file naming `actions.kind`; load_vector_agent reads it.
#pragma once

#include "lspi/agent_file.hpp"
#include "lspi/vector_agents.hpp"

#include <memory>
#include <string>

namespace lspi {

// The records of a vector-action agent (what save() writes).
RecordFile vector_agent_records(const VectorOnlineAgent& agent);
// Writes `agent` to `path` with `extra` text records besides (their names must not collide).
void save(const VectorOnlineAgent& agent, const std::string& path, const RecordFile& extra = {});
// Rebuilds the vector-action agent saved in `path` so that it continues exactly; `all`, if given,
// receives every record of the file. A file that does not describe one throws InvalidArgument
// naming the file and the reason.
std::unique_ptr<VectorOnlineAgent> load_vector_agent(const std::string& path, RecordFile* all = nullptr);
std::unique_ptr<VectorOnlineAgent> vector_agent_from_records(const RecordFile& file);

}  // namespace lspi
