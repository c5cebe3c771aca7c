// --mosaic COLUMNS pops the whole stack (or :count=N images) and pushes them side by side.
#include "focus/cli/command.h"
#include "focus/cli/mosaic.h"

#include <limits>

namespace {

constexpr int kMostInt = std::numeric_limits<int>::max();

bool mosaicCommand(focus::Session& s, const focus::Modifiers& m, const std::vector<std::string>& args)
{
    int columns = 0, count = int(s.stack.size()), pad = 0;
    std::string why;
    const focus::Modifiers columnArg = focus::Modifiers::parse("x:columns=" + args.at(0), nullptr);
    if (!columnArg.getInt("columns", columns, &why) || !m.getInt("count", count, 1, kMostInt, &why)
        || !m.getInt("pad", pad, 0, focus::kMostImageSide_px, &why))
        return s.fail("--mosaic: " + why);
    if (!s.top("--mosaic", size_t(count)))
        return false;
    std::vector<const OIIO::ImageBuf*> images;
    for (size_t i = s.stack.size() - size_t(count); i < s.stack.size(); ++i)
        images.push_back(s.stack[i].buf.get());
    auto sheet = std::make_shared<OIIO::ImageBuf>();
    if (!focus::mosaic(*sheet, images, columns, pad, s.nthreads))
        return s.fail("--mosaic: " + sheet->geterror());
    s.stack.resize(s.stack.size() - size_t(count));
    s.stack.push_back({sheet, "mosaic", {}});
    return true;
}

focus::CommandRegistrar mosaicRegistrar{focus::Command{
    "--mosaic", "COLUMNS", 1, "Replace the top images by one sheet of them side by side, COLUMNS per row",
    {{"count", "how many images from the top of the stack (default: all)"}, {"pad", "pixels between cells (default 0)"}},
    mosaicCommand}};

}  // namespace
