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
    void title(const std::string& s);
    std::string str() const;

  private:
    double sx(double x) const;
    double sy(double y) const;
    Box2 m_view;
    double m_scale;
    std::string m_body;
    std::string m_title;
};

/// Escapes &, <, >, " for XML text and attributes.
std::string xml_escape(const std::string& s);

} // namespace pdw
