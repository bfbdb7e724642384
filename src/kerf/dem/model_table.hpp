#pragma once
// Name tables of the contact sub-models (normal_models.hpp, damping_models.hpp,
// tangential_models.hpp), in the style of LAMMPS GRANULAR's sub-models registered by name:
// each kind lists its models once, in enum order, as {name, enum value, kernel(s)}. Parsing
// a config value, printing a model's name and the config's allowed values all come from
// that list, so a new model is its kernel (one file) and one entry in its table.
#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace kerf::dem {

/// True when entry i of `table` is the model whose enum value is i: the dispatchers index
/// the table by the enum (checked by a static_assert beside each table).
template <class Table>
constexpr bool inEnumOrder(const Table& table) {
  for (std::size_t i = 0; i < table.size(); ++i)
    if (static_cast<std::size_t>(table[i].model) != i) return false;
  return true;
}

/// The model called `name`; anything else throws std::invalid_argument naming `what` (the
/// kind, e.g. "contact law"), the value and the allowed names.
template <class Table>
auto parseModel(const Table& table, std::string_view name, std::string_view what) {
  for (const auto& entry : table)
    if (entry.name == name) return entry.model;
  // Appended piece by piece (GCC 12 warns, wrongly, on operator+ of a literal and a
  // temporary string).
  std::string msg("unknown ");
  msg.append(what).append(" \"").append(name).append("\" (expected ");
  for (std::size_t i = 0; i < table.size(); ++i) {
    if (i > 0) msg.append(i + 1 == table.size() ? " or " : ", ");
    msg.append("\"").append(table[i].name).append("\"");
  }
  msg.append(")");
  throw std::invalid_argument(msg);
}

/// The name of `model` in `table`; an enum value outside the table throws.
template <class Table, class Model>
std::string_view modelName(const Table& table, Model model) {
  const auto i = static_cast<std::size_t>(model);
  if (i >= table.size()) throw std::invalid_argument("invalid contact sub-model value");
  return table[i].name;
}

/// Every name of `table`, in table order (the config's allowed values).
template <class Table>
std::vector<std::string> modelNames(const Table& table) {
  std::vector<std::string> names;
  for (const auto& entry : table) names.emplace_back(entry.name);
  return names;
}

}  // namespace kerf::dem
