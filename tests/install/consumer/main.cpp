// Built against an installed focus package: a lens given as --lens's modifiers (focus::cli), its depth of field
// (focus::focus), and the colour config the library finds beside itself, one "key value" per line.
#include <focus/cli/command.h>
#include <focus/color.h>
#include <focus/lens.h>

#include <iomanip>
#include <iostream>
#include <string>

int main(int argc, char** argv)
{
    const std::string argument = argc > 1 ? argv[1] : "--lens:focal=55:fstop=2.8:focus=550";
    const focus::Modifiers m = focus::Modifiers::parse(argument, nullptr);
    focus::Lens lens;
    lens.sceneUnits = focus::LengthUnit::Millimetre;
    std::string why;
    if (!m.getNumber("focal", lens.focalLength_mm, &why) || !m.getNumber("fstop", lens.fNumber, &why)
        || !m.getNumber("focus", lens.focusDistance_mm, &why)) {
        std::cerr << why << "\n";
        return 1;
    }
    const focus::DepthOfField dof = focus::depthOfField(lens);
    std::cout << std::setprecision(17) << "hyperfocal_mm " << dof.hyperfocal_mm << "\nnear_mm " << dof.near_mm
              << "\nfar_mm " << dof.far_mm << "\nconfig " << focus::ColorConfig::bundledConfigPath() << "\n";
    return 0;
}
