#include "core/svg.hpp"

#include "core/text.hpp"

#include <algorithm>
#include <cmath>

namespace pdw {

std::string xml_escape(const std::string& raw) {
    const std::string s = single_line(raw); // XML 1.0 forbids most control characters
    std::string out;
    out.reserve(s.size());
    for (char c : s) {
        switch (c) {
        case '&':
            out += "&amp;";
            break;
        case '<':
            out += "&lt;";
            break;
        case '>':
            out += "&gt;";
            break;
        case '"':
            out += "&quot;";
            break;
        default:
            out += c;
        }
    }
    return out;
}

double text_width(const std::string& text, double size_mm) {
    std::size_t chars = 0;
    for (unsigned char c : text)
        chars += (c & 0xc0) != 0x80; // UTF-8: count the first byte of each character
    return 0.6 * size_mm * static_cast<double>(chars);
}

double fitting_font(const std::string& text, double width_mm, double max_size_mm) {
    const double at_one = text_width(text, 1.0);
    return at_one > 0 ? std::min(max_size_mm, width_mm / at_one) : max_size_mm;
}

SvgWriter::SvgWriter(Box2 view, double px_per_mm) : m_view(view), m_scale(px_per_mm) {}

double SvgWriter::sx(double x) const {
    return (x - m_view.x_min) * m_scale;
}
double SvgWriter::sy(double y) const {
    return (m_view.y_max - y) * m_scale;
}

static std::string num(double v) {
    return format_fixed(v, 2);
}

void SvgWriter::polyline(const std::vector<Vec2>& pts, const std::string& stroke, double width_mm,
                         bool closed, const std::string& extra) {
    if (pts.empty())
        return;
    m_body += closed ? "<polygon points=\"" : "<polyline points=\"";
    for (const auto& p : pts)
        m_body += num(sx(p.x)) + "," + num(sy(p.y)) + " ";
    m_body += "\" fill=\"none\" stroke=\"" + stroke + "\" stroke-width=\"" +
              num(width_mm * m_scale) + "\" stroke-linejoin=\"round\" " + extra + "/>\n";
}

void SvgWriter::line(Vec2 a, Vec2 b, const std::string& stroke, double width_mm,
                     const std::string& extra) {
    m_body += "<line x1=\"" + num(sx(a.x)) + "\" y1=\"" + num(sy(a.y)) + "\" x2=\"" + num(sx(b.x)) +
              "\" y2=\"" + num(sy(b.y)) + "\" stroke=\"" + stroke + "\" stroke-width=\"" +
              num(width_mm * m_scale) + "\" " + extra + "/>\n";
}

void SvgWriter::circle(Vec2 c, double r_mm, const std::string& fill, const std::string& stroke) {
    m_body += "<circle cx=\"" + num(sx(c.x)) + "\" cy=\"" + num(sy(c.y)) + "\" r=\"" +
              num(r_mm * m_scale) + "\" fill=\"" + fill + "\" stroke=\"" + stroke + "\"/>\n";
}

void SvgWriter::text(Vec2 at, const std::string& s, double size_mm, const std::string& fill,
                     const std::string& anchor) {
    m_body += "<text x=\"" + num(sx(at.x)) + "\" y=\"" + num(sy(at.y)) + "\" font-size=\"" +
              num(size_mm * m_scale) + "\" font-family=\"sans-serif\" text-anchor=\"" + anchor +
              "\" fill=\"" + fill + "\">" + xml_escape(s) + "</text>\n";
}

void SvgWriter::begin_group(const std::string& tooltip, const std::string& attributes) {
    m_body += "<g";
    if (!attributes.empty())
        m_body += " " + attributes;
    m_body += ">";
    if (!tooltip.empty())
        m_body += "<title>" + xml_escape(tooltip) + "</title>";
    m_body += "\n";
}

void SvgWriter::end_group() {
    m_body += "</g>\n";
}

void SvgWriter::scale_bar(Vec2 at, double max_length_mm, double font_mm) {
    if (!(max_length_mm > 0))
        return;
    double step = std::pow(10.0, std::floor(std::log10(max_length_mm)));
    double len = step;
    for (double k : {5.0, 2.0, 1.0})
        if (k * step <= max_length_mm) {
            len = k * step;
            break;
        }
    const double tick = 0.4 * font_mm, w = 0.12 * font_mm;
    line(at, at + Vec2{len, 0}, "#000000", w);
    line(at + Vec2{0, -tick}, at + Vec2{0, tick}, "#000000", w);
    line(at + Vec2{len, -tick}, at + Vec2{len, tick}, "#000000", w);
    text(at + Vec2{len / 2, tick + 0.3 * font_mm}, format_number(len, 3) + " mm", font_mm,
         "#000000");
}

void SvgWriter::title(const std::string& s) {
    m_title = s;
}

std::string SvgWriter::str() const {
    double w = (m_view.x_max - m_view.x_min) * m_scale;
    double h = (m_view.y_max - m_view.y_min) * m_scale;
    std::string out = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
    out += "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + num(w) + "\" height=\"" + num(h) +
           "\" viewBox=\"0 0 " + num(w) + " " + num(h) + "\">\n";
    if (!m_title.empty())
        out += "<title>" + xml_escape(m_title) + "</title>\n";
    out += "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
    out += m_body;
    out += "</svg>\n";
    return out;
}

} // namespace pdw
