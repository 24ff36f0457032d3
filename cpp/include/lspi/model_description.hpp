// What the native FMU hosts need from a modelDescription.xml (FMI 2.0 here, FMI 3.0 in
// parse_model_description_fmi3): the root's fmiVersion, guid, modelName and
// numberOfEventIndicators, the CoSimulation and ModelExchange modelIdentifiers, the
// DefaultExperiment stepSize, every ScalarVariable with its type element, and the
// ModelStructure's Derivatives (one per continuous state of a Model Exchange FMU). A small XML scanner of our own (no XML library to ship):
// it checks that the document is well formed (matching tags, quoted attributes, known entities)
// and reads only the elements above, at their place in the FMI schema, so that the same names
// inside vendor annotations or type definitions are never mistaken for them.
#pragma once

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace lspi {

// The file is missing, not well-formed XML, or lacks an attribute the FMI 2.0 schema requires.
// The message names the file and, for a parse error, the line.
class ModelDescriptionError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Other: an FMI 3.0 type with no FMI 2.0 counterpart (Float32, Int8, ..., UInt64, Binary); its
// name is in ScalarVariable::type_name.
enum class VariableType { Real, Integer, Boolean, String, Enumeration, Other };
// (FMI 3.0 Boolean maps to Boolean; the hosts tell the FMI 3.0 integer types apart by type_name.)

const char* to_string(VariableType type) noexcept;

struct ScalarVariable {
  std::string name;
  std::uint32_t value_reference = 0;  // fmi2ValueReference is an unsigned int
  std::string causality = "local";         // FMI 2.0 default
  std::string variability = "continuous";  // FMI 2.0 default
  std::string initial;                     // empty when the attribute is absent
  VariableType type = VariableType::Real;  // FMI 3.0: Float64 -> Real, Int32 -> Integer; else Other
  std::string type_name = "Real";          // the type element as written: "Real", "Float64", "Int64", ...
  std::optional<std::string> start;  // the start attribute of the type element, as written
  // The min and max attributes, as written (FMI 2.0: of the type element; FMI 3.0: of the
  // variable element), or else those of its declaredType's definition in <TypeDefinitions>; the
  // hosts read them for integer variables (discrete_values.hpp).
  std::optional<std::string> min, max;
  std::string declared_type;  // the declaredType attribute ("" for none)
  bool min_inherited = false, max_inherited = false;  // min / max taken from the declaredType
};

struct ModelDescription {
  std::string fmi_version;
  std::string guid;  // FMI 2.0 guid; FMI 3.0 instantiationToken
  std::string model_name;
  bool has_co_simulation = false;
  std::string model_identifier;  // of the CoSimulation element; empty without one
  bool has_model_exchange = false;
  std::string model_exchange_identifier;  // of the ModelExchange element; empty without one
  bool completed_integrator_step_not_needed = false;  // ModelExchange's attribute of that name
  // The CoSimulation element's canGetAndSetFMUstate: fmi2GetFMUstate / fmi2SetFMUstate may be used.
  bool can_get_and_set_fmu_state = false;
  std::size_t number_of_event_indicators = 0;
  // ModelStructure/Derivatives: the index (1-based, as in the XML) of each state derivative, in
  // order; their number is the number of continuous states.
  std::vector<std::size_t> derivative_indices;
  bool has_scheduled_execution = false;  // FMI 3.0 only
  std::optional<double> default_step_size;  // DefaultExperiment stepSize, when given
  std::vector<ScalarVariable> variables;    // in document order: variables[i] has index i + 1

  // The variable called `name`, or nullptr.
  const ScalarVariable* find(std::string_view name) const noexcept;
};

// Parses the text of a modelDescription.xml; `origin` names it in error messages.
ModelDescription parse_model_description(std::string_view xml, const std::string& origin);

// Reads and parses the file at `path`.
ModelDescription read_model_description(const std::string& path);

// The FMI 3.0 reader (model_description_fmi3.cpp): the root's fmiVersion (3.x), instantiationToken
// (into guid) and modelName, the CoSimulation modelIdentifier, which other interfaces exist, the
// DefaultExperiment stepSize, and every variable of ModelVariables (Float64, Int32, ...) with its
// start attribute. What the native FMI 3.0 host does not support is refused with a
// ModelDescriptionError naming the variable and the rule: an fmiVersion other than 3.x, Clock
// variables, clocked variables (a clocks attribute) and arrays (a Dimension element).
ModelDescription parse_model_description_fmi3(std::string_view xml, const std::string& origin);
ModelDescription read_model_description_fmi3(const std::string& path);

}  // namespace lspi
