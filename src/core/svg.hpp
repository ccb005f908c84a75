#pragma once
// A minimal SVG writer for the top-view pictures (`pdwcam show`). Coordinates in mm, y up.

#include "core/geometry.hpp"

#include <string>
#include <vector>

namespace pdw {

class SvgWriter {
  public:
    /// `view`: the region in mm to draw (y up; flipped on output). `px_per_mm`: output scale.
    SvgWriter(Box2 view, double px_per_mm);
    void polyline(const std::vector<Vec2>& pts, const std::string& stroke, double width_mm,
                  bool closed = false, const std::string& extra = "");
    void line(Vec2 a, Vec2 b, const std::string& stroke, double width_mm,
              const std::string& extra = "");
    void circle(Vec2 c, double r_mm, const std::string& fill, const std::string& stroke = "none");
    void text(Vec2 at, const std::string& s, double size_mm, const std::string& fill,
              const std::string& anchor = "middle");
    /// Opens a group of the elements that follow, with a tooltip (<title>, shown on hover) and
    /// extra attributes (e.g. data-crossing="12"); close it with end_group().
    void begin_group(const std::string& tooltip, const std::string& attributes = "");
    void end_group();
    void title(const std::string& s);
    /// A scale bar at `at` (its left end) of a round length (1, 2 or 5 x 10^k mm) no longer than
    /// `max_length_mm`, labelled "10 mm".
    void scale_bar(Vec2 at, double max_length_mm, double font_mm);
    std::string str() const;

  private:
    double sx(double x) const;
    double sy(double y) const;
    Box2 m_view;
    double m_scale;
    std::string m_body;
    std::string m_title;
};

/// About how wide `text` is at `size_mm` in a sans serif (0.6 em per character).
double text_width(const std::string& text, double size_mm);
/// The font size (mm) at which `text` fits in `width_mm`, at most `max_size_mm`.
double fitting_font(const std::string& text, double width_mm, double max_size_mm);

/// Escapes &, <, >, " for XML text and attributes.
std::string xml_escape(const std::string& s);

} // namespace pdw
