#include "focus/units.h"

namespace focus {

double millimetresPer(LengthUnit unit)
{
    switch (unit) {
    case LengthUnit::Millimetre: return 1.0;
    case LengthUnit::Centimetre: return 10.0;
    case LengthUnit::Metre: return 1000.0;
    case LengthUnit::Inch: return 25.4;
    case LengthUnit::Foot: return 304.8;
    }
    return 1.0;
}

std::optional<LengthUnit> parseLengthUnit(const std::string& name)
{
    if (name == "mm") return LengthUnit::Millimetre;
    if (name == "cm") return LengthUnit::Centimetre;
    if (name == "m") return LengthUnit::Metre;
    if (name == "in") return LengthUnit::Inch;
    if (name == "ft") return LengthUnit::Foot;
    return std::nullopt;
}

const char* lengthUnitName(LengthUnit unit)
{
    switch (unit) {
    case LengthUnit::Millimetre: return "mm";
    case LengthUnit::Centimetre: return "cm";
    case LengthUnit::Metre: return "m";
    case LengthUnit::Inch: return "in";
    case LengthUnit::Foot: return "ft";
    }
    return "m";
}

}  // namespace focus
