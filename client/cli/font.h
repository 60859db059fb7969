// font.h: a tiny built-in 5x7 bitmap font for the labels of rendered pictures.
#pragma once

#include <array>
#include <cstdint>
#include <string_view>

#include "png_writer.h"

namespace ogskel::cli {

using Rgb = std::array<std::uint8_t, 3>;

// Upper- and lower-case letters, digits and common punctuation; anything
// else is drawn as '?'. Glyphs are 5x7 cells on a 6x9 grid,
// magnified by `scale`; (x, y) is the top-left corner.
void DrawText(Image& image, int x, int y, std::string_view text, int scale, Rgb color);
int TextWidth(std::string_view text, int scale);
inline int TextHeight(int scale) { return 7 * scale; }

}  // namespace ogskel::cli
