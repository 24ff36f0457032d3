// The FMI 3.0 model-description reader: the same ModelDescription as the FMI 2.0 reader, from the
// FMI 3.0 schema (fmi3ModelDescription.xsd), where a variable is one element named by its type
// (<Float64 name=... valueReference=... start=.../>) directly under <ModelVariables>. It uses the
// FMI 2.0 reader's XML scanner (xml_scanner.hpp), so both accept and reject the same XML.
#include "lspi/model_description.hpp"

#include "xml_scanner.hpp"

#include <optional>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <utility>

namespace lspi {
namespace {

using xml::Scanner;
using xml::Tag;

// The variable elements of FMI 3.0 (section 2.4.7) and the VariableType each maps to.
bool variable_element(std::string_view name, VariableType& type) noexcept {
  static const std::pair<std::string_view, VariableType> kTypes[] = {
      {"Float64", VariableType::Real},   {"Int32", VariableType::Integer},  {"Boolean", VariableType::Boolean},
      {"String", VariableType::String},  {"Enumeration", VariableType::Enumeration},
      {"Float32", VariableType::Other},  {"Int8", VariableType::Other},     {"UInt8", VariableType::Other},
      {"Int16", VariableType::Other},    {"UInt16", VariableType::Other},   {"UInt32", VariableType::Other},
      {"Int64", VariableType::Other},    {"UInt64", VariableType::Other},   {"Binary", VariableType::Other},
      {"Clock", VariableType::Other}};
  for (const auto& [n, t] : kTypes)
    if (n == name) {
      type = t;
      return true;
    }
  return false;
}

}  // namespace

ModelDescription parse_model_description_fmi3(std::string_view text, const std::string& origin) {
  ModelDescription md;
  Scanner scanner(text, origin);
  std::vector<std::string_view> open;  // names of the open elements, root first
  bool root_seen = false;
  std::unordered_set<std::string> names;
  std::unordered_map<std::uint64_t, std::string> by_reference;  // value reference -> name
  // <TypeDefinitions>: each type's element name (Float64Type, Int32Type, ...) and its min and max,
  // which a variable with that declaredType takes where it declares none itself.
  struct DeclaredType {
    std::string element;
    std::optional<std::string> min, max;
  };
  std::unordered_map<std::string, DeclaredType> types;
  const char* const kUnsupported = "; the native FMI 3.0 host runs scalar, unclocked variables only";

  Tag tag;
  bool is_end = false;
  while (scanner.next(tag, is_end)) {
    if (is_end) {
      if (open.empty() || open.back() != tag.name)
        scanner.fail(tag.position, "end tag </" + std::string(tag.name) + "> does not match " +
                                       (open.empty() ? std::string("any open element")
                                                     : "<" + std::string(open.back()) + ">"));
      open.pop_back();
      continue;
    }

    const std::size_t depth = open.size();
    if (depth == 0) {
      if (root_seen) scanner.fail(tag.position, "content after the root element");
      if (tag.name != "fmiModelDescription")
        scanner.fail(tag.position, "the root element is <" + std::string(tag.name) + ">, expected <fmiModelDescription>");
      root_seen = true;
      md.fmi_version = xml::required(scanner, tag, "fmiVersion");
      // Checked before any other attribute: an FMI 1.0 or 2.0 file fails here, with its version,
      // rather than on an attribute FMI 3.0 requires (instantiationToken).
      if (md.fmi_version.rfind("3.", 0) != 0)
        scanner.fail(tag.position, "fmiVersion is '" + md.fmi_version + "', expected FMI 3.0 ('3.x')");
      md.guid = xml::required(scanner, tag, "instantiationToken");
      md.model_name = xml::required(scanner, tag, "modelName");
    } else if (depth == 1) {
      if (tag.name == "CoSimulation") {
        md.has_co_simulation = true;
        md.model_identifier = xml::required(scanner, tag, "modelIdentifier");
      } else if (tag.name == "ModelExchange") {
        md.has_model_exchange = true;
      } else if (tag.name == "ScheduledExecution") {
        md.has_scheduled_execution = true;
      } else if (tag.name == "DefaultExperiment") {
        if (const std::string* step = tag.find("stepSize"))
          md.default_step_size = xml::parse_double(scanner, tag, "stepSize", *step);
      }
    } else if (depth == 2 && open[1] == "TypeDefinitions") {
      DeclaredType declared{std::string(tag.name), std::nullopt, std::nullopt};
      if (const std::string* min = tag.find("min")) declared.min = *min;
      if (const std::string* max = tag.find("max")) declared.max = *max;
      const std::string name = xml::required(scanner, tag, "name");
      if (!types.emplace(name, std::move(declared)).second)
        scanner.fail(tag.position, "two type definitions are called '" + name + "'");
    } else if (depth == 2 && open[1] == "ModelVariables") {
      VariableType type;
      if (!variable_element(tag.name, type))
        scanner.fail(tag.position, "<" + std::string(tag.name) + "> is not an FMI 3.0 variable element");
      ScalarVariable v;
      v.name = xml::required(scanner, tag, "name");
      v.value_reference = xml::parse_value_reference(scanner, tag, xml::required(scanner, tag, "valueReference"));
      v.type = type;
      v.type_name = std::string(tag.name);
      // FMI 3.0 defaults: causality local; variability continuous for floats, discrete otherwise.
      v.variability = (tag.name == "Float64" || tag.name == "Float32") ? "continuous" : "discrete";
      if (const std::string* c = tag.find("causality")) v.causality = *c;
      if (const std::string* c = tag.find("variability")) v.variability = *c;
      if (const std::string* c = tag.find("initial")) v.initial = *c;
      if (const std::string* start = tag.find("start")) v.start = *start;
      if (const std::string* min = tag.find("min")) v.min = *min;
      if (const std::string* max = tag.find("max")) v.max = *max;
      if (const std::string* declared = tag.find("declaredType")) {
        const auto found = types.find(*declared);
        if (found == types.end())
          scanner.fail(tag.position, "variable '" + v.name + "' has declaredType '" + *declared +
                                         "', which no type in <TypeDefinitions> defines");
        if (found->second.element != v.type_name + "Type")
          scanner.fail(tag.position, "variable '" + v.name + "' (" + v.type_name + ") has declaredType '" + *declared +
                                         "', which is a <" + found->second.element + ">, not a <" + v.type_name + "Type>");
        v.declared_type = *declared;
        if (!v.min && found->second.min) v.min = found->second.min, v.min_inherited = true;
        if (!v.max && found->second.max) v.max = found->second.max, v.max_inherited = true;
      }
      if (tag.name == "Clock")
        scanner.fail(tag.position, "variable '" + v.name + "' is a Clock: FMI 3.0 clocks are not supported" + kUnsupported);
      if (tag.find("clocks"))
        scanner.fail(tag.position, "variable '" + v.name + "' is clocked (clocks=\"" + *tag.find("clocks") +
                                       "\"): FMI 3.0 clocks are not supported" + kUnsupported);
      if (!names.insert(v.name).second) scanner.fail(tag.position, "two variables are called '" + v.name + "'");
      // FMI 3.0 gives every variable its own value reference (aliases are <Alias> elements): a
      // shared one would read or set another variable in its place.
      const auto owner = by_reference.emplace(v.value_reference, v.name);
      if (!owner.second)
        scanner.fail(tag.position, "variables '" + owner.first->second + "' and '" + v.name +
                                       "' have the same valueReference " + std::to_string(v.value_reference) +
                                       " (FMI 3.0 requires a unique one per variable)");
      md.variables.push_back(std::move(v));
    } else if (depth == 3 && open[1] == "ModelVariables" && tag.name == "Dimension") {
      scanner.fail(tag.position, "variable '" + md.variables.back().name +
                                     "' is an array (it has a <Dimension>): arrays are not supported" + kUnsupported);
    }
    if (!tag.self_closing) open.push_back(tag.name);
  }
  if (!root_seen) scanner.fail(text.size(), "no <fmiModelDescription> element");
  if (!open.empty()) scanner.fail(text.size(), "the document ends inside <" + std::string(open.back()) + ">");
  return md;
}

ModelDescription read_model_description_fmi3(const std::string& path) {
  return parse_model_description_fmi3(xml::read_file(path), path);
}

}  // namespace lspi
