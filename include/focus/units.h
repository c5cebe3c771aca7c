// Scene length units. Depth values and focus distances are in scene units; focal length and film back are mm.
#pragma once
#include <optional>
#include <string>

namespace focus {

enum class LengthUnit { Millimetre, Centimetre, Metre, Inch, Foot };

/// Millimetres in one of `unit`.
double millimetresPer(LengthUnit unit);

/// Parses "mm", "cm", "m", "in", "ft"; nullopt for anything else.
std::optional<LengthUnit> parseLengthUnit(const std::string& name);

/// The short name, as accepted by parseLengthUnit.
const char* lengthUnitName(LengthUnit unit);

}  // namespace focus
