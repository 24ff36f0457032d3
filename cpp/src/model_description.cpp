#include "lspi/model_description.hpp"

#include "xml_scanner.hpp"

#include <algorithm>
#include <charconv>
#include <fstream>
#include <limits>
#include <sstream>
#include <optional>
#include <unordered_map>
#include <unordered_set>
#include <utility>

namespace lspi {

namespace {
constexpr std::size_t kMaxEventIndicators = 1000000;
}  // namespace

const char* to_string(VariableType type) noexcept {
  switch (type) {
    case VariableType::Real: return "Real";
    case VariableType::Integer: return "Integer";
    case VariableType::Boolean: return "Boolean";
    case VariableType::String: return "String";
    case VariableType::Enumeration: return "Enumeration";
    case VariableType::Other: return "Other";
  }
  return "unknown";
}

const ScalarVariable* ModelDescription::find(std::string_view name) const noexcept {
  for (const ScalarVariable& v : variables)
    if (v.name == name) return &v;
  return nullptr;
}

namespace {

using xml::Scanner;
using xml::Tag;
using xml::parse_count;
using xml::parse_double;
using xml::parse_value_reference;
using xml::required;
using xml::trimmed;

bool type_element(std::string_view name, VariableType& type) noexcept {
  static const std::pair<std::string_view, VariableType> kTypes[] = {
      {"Real", VariableType::Real},       {"Integer", VariableType::Integer},
      {"Boolean", VariableType::Boolean}, {"String", VariableType::String},
      {"Enumeration", VariableType::Enumeration}};
  for (const auto& [n, t] : kTypes)
    if (n == name) {
      type = t;
      return true;
    }
  return false;
}

}  // namespace

ModelDescription parse_model_description(std::string_view xml, const std::string& origin) {
  ModelDescription md;
  Scanner scanner(xml, origin);
  std::vector<std::string_view> open;  // names of the open elements, root first
  bool root_seen = false;
  bool in_variable = false, variable_typed = false;
  std::size_t variable_position = 0;
  std::unordered_set<std::string> names;
  // <TypeDefinitions>: each SimpleType's min and max, which a variable with that declaredType takes
  // where it declares none itself (FMI 2.0 section 2.2.3).
  struct SimpleType {
    std::string element;  // its type element: "Real", "Integer", ...; "" until read
    std::optional<std::string> min, max;
  };
  std::unordered_map<std::string, SimpleType> types;
  std::string simple_type;

  const auto finish_variable = [&](std::size_t position) {
    if (!variable_typed)
      scanner.fail(position, "ScalarVariable '" + md.variables.back().name +
                                 "' has no type element (Real, Integer, Boolean, String or Enumeration)");
    in_variable = false;
  };

  Tag tag;
  bool is_end = false;
  while (scanner.next(tag, is_end)) {
    if (is_end) {
      if (open.empty() || open.back() != tag.name)
        scanner.fail(tag.position, "end tag </" + std::string(tag.name) + "> does not match " +
                                       (open.empty() ? std::string("any open element")
                                                     : "<" + std::string(open.back()) + ">"));
      if (in_variable && open.size() == 3) finish_variable(tag.position);
      open.pop_back();
      continue;
    }

    const std::size_t depth = open.size();
    if (depth == 0) {
      if (root_seen) scanner.fail(tag.position, "content after the root element");
      if (tag.name != "fmiModelDescription")
        scanner.fail(tag.position, "the root element is <" + std::string(tag.name) + ">, expected <fmiModelDescription>");
      root_seen = true;
      md.fmi_version = required(scanner, tag, "fmiVersion");
      // FMI 3.0 has no guid (it has an instantiationToken): say which version it is instead.
      if (md.fmi_version.rfind("3.", 0) == 0 && tag.find("guid") == nullptr)
        scanner.fail(tag.position, "fmiVersion is '" + md.fmi_version +
                                       "': an FMI 3.0 model description, which this FMI 2.0 reader does not "
                                       "read (read_model_description_fmi3 and Fmi3Simulator do)");
      md.guid = required(scanner, tag, "guid");
      md.model_name = required(scanner, tag, "modelName");
      if (const std::string* n = tag.find("numberOfEventIndicators"))
        md.number_of_event_indicators = parse_count(scanner, tag, "numberOfEventIndicators", *n);
      // the host keeps a few doubles per indicator: a number no model has would only exhaust memory
      if (md.number_of_event_indicators > kMaxEventIndicators)
        scanner.fail(tag.position, "numberOfEventIndicators " + std::to_string(md.number_of_event_indicators) + " is more than the " +
                                       std::to_string(kMaxEventIndicators) + " this host supports");
    } else if (depth == 1) {
      if (tag.name == "CoSimulation") {
        md.has_co_simulation = true;
        md.model_identifier = required(scanner, tag, "modelIdentifier");
        if (const std::string* flag = tag.find("canGetAndSetFMUstate"))
          md.can_get_and_set_fmu_state = trimmed(*flag) == "true" || trimmed(*flag) == "1";
      } else if (tag.name == "ModelExchange") {
        md.has_model_exchange = true;
        md.model_exchange_identifier = required(scanner, tag, "modelIdentifier");
        if (const std::string* flag = tag.find("completedIntegratorStepNotNeeded"))
          md.completed_integrator_step_not_needed = trimmed(*flag) == "true" || trimmed(*flag) == "1";
      } else if (tag.name == "DefaultExperiment") {
        if (const std::string* step = tag.find("stepSize"))
          md.default_step_size = parse_double(scanner, tag, "stepSize", *step);
      }
    } else if (depth == 2 && open[1] == "TypeDefinitions" && tag.name == "SimpleType") {
      simple_type = required(scanner, tag, "name");
      if (!types.emplace(simple_type, SimpleType{}).second)
        scanner.fail(tag.position, "two SimpleTypes are called '" + simple_type + "'");
    } else if (depth == 3 && open[1] == "TypeDefinitions" && open[2] == "SimpleType") {
      SimpleType& type = types[simple_type];
      if (!type.element.empty())
        scanner.fail(tag.position, "SimpleType '" + simple_type + "' has two type elements");
      type.element = std::string(tag.name);
      if (const std::string* min = tag.find("min")) type.min = *min;
      if (const std::string* max = tag.find("max")) type.max = *max;
    } else if (depth == 2 && open[1] == "ModelVariables" && tag.name == "ScalarVariable") {
      ScalarVariable v;
      v.name = required(scanner, tag, "name");
      v.value_reference = parse_value_reference(scanner, tag, required(scanner, tag, "valueReference"));
      if (const std::string* c = tag.find("causality")) v.causality = *c;
      if (const std::string* c = tag.find("variability")) v.variability = *c;
      if (const std::string* c = tag.find("initial")) v.initial = *c;
      if (!names.insert(v.name).second)
        scanner.fail(tag.position, "two ScalarVariables are called '" + v.name + "'");
      md.variables.push_back(std::move(v));
      in_variable = true;
      variable_typed = false;
      variable_position = tag.position;
      if (tag.self_closing) finish_variable(variable_position);
    } else if (depth == 3 && open[1] == "ModelStructure" && open[2] == "Derivatives" && tag.name == "Unknown") {
      const std::size_t index = parse_count(scanner, tag, "index", required(scanner, tag, "index"));
      if (index == 0) scanner.fail(tag.position, "<Unknown> index 0 in <Derivatives> (indices start at 1)");
      md.derivative_indices.push_back(index);
    } else if (depth == 3 && in_variable) {
      VariableType type;
      if (type_element(tag.name, type)) {
        if (variable_typed)
          scanner.fail(tag.position, "ScalarVariable '" + md.variables.back().name + "' has two type elements");
        variable_typed = true;
        md.variables.back().type = type;
        md.variables.back().type_name = std::string(tag.name);
        if (const std::string* start = tag.find("start")) md.variables.back().start = *start;
        if (const std::string* min = tag.find("min")) md.variables.back().min = *min;
        if (const std::string* max = tag.find("max")) md.variables.back().max = *max;
        if (const std::string* declared = tag.find("declaredType")) {
          ScalarVariable& v = md.variables.back();
          const auto found = types.find(*declared);
          if (found == types.end())
            scanner.fail(tag.position, "ScalarVariable '" + v.name + "' has declaredType '" + *declared +
                                           "', which no SimpleType in <TypeDefinitions> defines");
          if (found->second.element != tag.name)
            scanner.fail(tag.position, "ScalarVariable '" + v.name + "' (" + std::string(tag.name) +
                                           ") has declaredType '" + *declared + "', a SimpleType of " +
                                           (found->second.element.empty() ? "no type" : "type " + found->second.element));
          v.declared_type = *declared;
          if (!v.min && found->second.min) v.min = found->second.min, v.min_inherited = true;
          if (!v.max && found->second.max) v.max = found->second.max, v.max_inherited = true;
        }
      }
    }
    if (!tag.self_closing) open.push_back(tag.name);
  }
  if (!root_seen) scanner.fail(xml.size(), "no <fmiModelDescription> element");
  if (!open.empty()) scanner.fail(xml.size(), "the document ends inside <" + std::string(open.back()) + ">");
  return md;
}

ModelDescription read_model_description(const std::string& path) {
  return parse_model_description(xml::read_file(path), path);
}

}  // namespace lspi
