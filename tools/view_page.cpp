// fbview's page data: every file's values and picture, and per frame its kept samples with
// what each rule gives (resolved again by the frame-buffer code), as JSON.
#include "tools/view_page.h"

#include <zlib.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cstdio>
#include <cstring>
#include <map>
#include <string_view>
#include <type_traits>

#include "framebuffers/base/json.h"
#include "framebuffers/convert.h"
#include "framebuffers/pixel_filter.h"
#include "output/byte_sink.h"
#include "tools/contact_sheet.h"
#include "tools/fbview_template.h"
#include "tools/image_kind.h"

namespace fbtrace::tools {
namespace {

constexpr std::string_view kDataLine = "<!--FBVIEW_DATA-->";

// ---- JSON pieces ----

// A JSON string that can stand inside the page's <script> element.
std::string quote(std::string_view s) {
    std::string out;
    append_json_string(out, s, true);
    return out;
}

std::string number(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.9g", v);
    return buf;
}

std::string list(const std::vector<std::string>& items) {
    std::string out = "[";
    for (std::size_t i = 0; i < items.size(); ++i)
        out += (i ? "," : "") + items[i];
    return out + "]";
}

std::string quoted_list(const std::vector<std::string>& names) {
    std::vector<std::string> q;
    for (const std::string& n : names)
        q.push_back(quote(n));
    return list(q);
}

std::string base64(std::span<const std::uint8_t> bytes) {
    static constexpr char kDigits[] =
        "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    out.reserve((bytes.size() + 2) / 3 * 4);
    for (std::size_t i = 0; i < bytes.size(); i += 3) {
        const std::uint32_t b0 = bytes[i];
        const std::uint32_t b1 = i + 1 < bytes.size() ? bytes[i + 1] : 0;
        const std::uint32_t b2 = i + 2 < bytes.size() ? bytes[i + 2] : 0;
        const std::uint32_t v = b0 << 16 | b1 << 8 | b2;
        out += kDigits[v >> 18 & 63];
        out += kDigits[v >> 12 & 63];
        out += i + 1 < bytes.size() ? kDigits[v >> 6 & 63] : '=';
        out += i + 2 < bytes.size() ? kDigits[v & 63] : '=';
    }
    return out;
}

// zlib-wrapped deflate, what the browser's DecompressionStream("deflate") reads.
std::vector<std::uint8_t> deflate(std::span<const std::uint8_t> bytes) {
    uLongf size = compressBound(static_cast<uLong>(bytes.size()));
    std::vector<std::uint8_t> out(size);
    if (compress2(out.data(), &size, bytes.data(), static_cast<uLong>(bytes.size()), 9) != Z_OK)
        return {};
    out.resize(size);
    return out;
}

// A typed array: {"dtype", "n", "shuffle", "z"}: the little-endian elements as byte planes
// (byte 0 of every element, then byte 1, ...: the high bytes of floats repeat and deflate
// well), deflated and in base64.
template <typename T>
std::string array(const std::vector<T>& values, const char* dtype) {
    constexpr std::size_t k = sizeof(T);
    const std::size_t n = values.size();
    std::vector<std::uint8_t> planes(n * k);
    for (std::size_t i = 0; i < n; ++i) {
        std::uint32_t bits = 0;
        if constexpr (std::is_same_v<T, float>)
            bits = std::bit_cast<std::uint32_t>(values[i]);
        else
            bits = static_cast<std::uint32_t>(values[i]);
        for (std::size_t j = 0; j < k; ++j)
            planes[j * n + i] = static_cast<std::uint8_t>(bits >> (8 * j));
    }
    std::string out = "{\"dtype\":\"";
    out += dtype;
    out += "\",\"n\":";
    out += std::to_string(n);
    out += ",\"shuffle\":";
    out += std::to_string(k);
    out += ",\"z\":\"";
    out += base64(deflate(planes));
    out += "\"}";
    return out;
}

// ---- files ----

std::vector<std::string> generic_channels(int n) {
    std::vector<std::string> names;
    for (int c = 0; c < n; ++c) {
        std::string name = "c";
        name += std::to_string(c);
        names.push_back(std::move(name));
    }
    return names;
}

// `names` split at spaces when there are `n` of them, else c0, c1, ...
std::vector<std::string> channel_names(std::string_view names, int n) {
    std::vector<std::string> out;
    for (const std::string_view w : words(names))
        out.emplace_back(w);
    return static_cast<int>(out.size()) == n ? out : generic_channels(n);
}

std::string_view semantic_of(Visual v, fb::Semantic s) {
    switch (v) {
        case Visual::kColour:
        case Visual::kDeep:
            return "colour";
        case Visual::kDepth:
            return "depth";
        case Visual::kNormal:
            return "normal";
        case Visual::kMotion:
            return "motion";
        case Visual::kLabel:
            return "label";
        case Visual::kGrey:
            return s == fb::Semantic::kCoverage ? "coverage" : "scalar";
        case Visual::kBit:
            return "scalar";
        default:
            return "vector";
    }
}

// The picture of a layer as fbsheet draws it, as a PNG data URL.
std::optional<std::string> picture(const fb::TypedImage& image, Visual visual, std::string& error) {
    const std::optional<Canvas> canvas = visualise(image, visual, image.width, image.height, error);
    if (!canvas) return std::nullopt;
    const output::FormatDesc* png = output::find_format("png");
    output::ByteSink sink;
    if (!png || !png->write(to_image(*canvas), {}, sink) || !sink.ok()) {
        error = "cannot encode a PNG picture" + (sink.ok() ? "" : ": " + sink.error());
        return std::nullopt;
    }
    return "data:image/png;base64," + base64(sink.bytes());
}

// The values a layer holds: decoded as fbtrace reads them back (8- and 16-bit as v/max, rgbe
// decoded, labels as integers), with their channel names; the stored integers of integer
// formats beside them.
struct LayerValues {
    std::vector<std::string> channels;
    bool integer = false;
    std::string values, stored;
};

LayerValues layer_values(const output::ImageLayer& layer) {
    const fb::TypedImage& im = layer.image;
    LayerValues out;
    const fb::Semantic semantic = fb::data_type(im.type).semantic;
    std::string error;
    std::optional<fb::Plane> plane;
    if (semantic != fb::Semantic::kRanks && semantic != fb::Semantic::kDeep)
        plane = fb::to_plane(im, error);
    if (plane && plane->integer) {
        out.integer = true;
        out.channels = channel_names(kind_of(im.type).values, plane->components);
        out.values =
            array(std::vector<std::uint32_t>(plane->labels.begin(), plane->labels.end()), "u32");
    } else if (plane) {
        out.channels = channel_names(kind_of(im.type).values, plane->components);
        out.values = array(std::vector<float>(plane->values.begin(), plane->values.end()), "f32");
    } else {  // Cryptomatte ranks and deep records: the components as stored
        const int n = im.components();
        out.channels =
            static_cast<int>(layer.channels.size()) == n ? layer.channels : generic_channels(n);
        std::vector<float> v;
        v.reserve(im.values());
        for (int y = 0; y < im.height; ++y)
            for (int x = 0; x < im.width; ++x)
                for (int c = 0; c < n; ++c)
                    v.push_back(im.float_at(x, y, c));
        out.values = array(v, "f32");
    }
    const fb::ComponentType ct = im.component();
    if (ct == fb::ComponentType::kU8 || ct == fb::ComponentType::kU16 ||
        ct == fb::ComponentType::kBit) {
        std::vector<std::uint16_t> stored;
        stored.reserve(im.values());
        for (int y = 0; y < im.height; ++y)
            for (int x = 0; x < im.width; ++x)
                for (int c = 0; c < im.components(); ++c)
                    stored.push_back(static_cast<std::uint16_t>(im.uint_at(x, y, c)));
        if (ct == fb::ComponentType::kU16) {
            out.stored = array(stored, "u16");
        } else {
            out.stored = array(std::vector<std::uint8_t>(stored.begin(), stored.end()), "u8");
        }
    }
    return out;
}

// "+rgba=rgba_fp" -> the rule "+rgba"; coverage has one rule.
std::string rule_of(std::string_view item) {
    const std::string_view buffer = item.substr(1, item.find('=') - 1);
    if (buffer == "coverage") return "coverage";
    std::string rule(1, item.empty() ? '-' : item[0]);
    rule.append(buffer);
    return rule;
}

std::vector<std::string> items_of(const std::string& types) {
    std::vector<std::string> items;
    std::size_t start = 0;
    while (start <= types.size()) {
        const std::size_t comma = std::min(types.find(',', start), types.size());
        if (comma > start) items.push_back(types.substr(start, comma - start));
        start = comma + 1;
    }
    return items;
}

struct Placed {
    int frame = -1;                  // the frame that wrote it, -1 none
    std::size_t statement = 0;       // which of its file statements
    std::vector<std::string> rules;  // per layer
};

// The last frame whose file statement names `name` (a later frame's file replaces an
// earlier one's), with the statement's rules.
Placed place(const std::string& name, const std::vector<fb::SampleFrame>& frames) {
    Placed placed;
    const std::filesystem::path file = std::filesystem::path(name).lexically_normal();
    for (std::size_t f = 0; f < frames.size(); ++f)
        for (const fb::SampleFileStatement& s : frames[f].info.statements) {
            const std::filesystem::path written = std::filesystem::path(s.file).lexically_normal();
            if (written != file && written.filename() != file) continue;
            placed.frame = static_cast<int>(f);
            placed.statement = static_cast<std::size_t>(&s - frames[f].info.statements.data());
            placed.rules.clear();
            for (const std::string& item : items_of(s.types))
                placed.rules.push_back(rule_of(item));
        }
    return placed;
}

std::optional<std::vector<std::string>> file_json(const ViewFile& vf, const Placed& placed,
                                                  std::string& error) {
    std::vector<std::string> layers;
    for (std::size_t k = 0; k < vf.file.layers.size(); ++k) {
        const output::ImageLayer& layer = vf.file.layers[k];
        const Visual visual = visual_of(layer);
        const std::optional<std::string> image = picture(layer.image, visual, error);
        if (!image) {
            error = vf.name + ": " + error;
            return std::nullopt;
        }
        const LayerValues values = layer_values(layer);
        const fb::DataTypeDesc& type = fb::data_type(layer.image.type);
        std::string rule;
        if (placed.rules.size() == vf.file.layers.size()) rule = placed.rules[k];
        std::string name = vf.name;
        if (vf.file.layered) name += " " + layer.label;
        std::string j = "{\"name\":" + quote(name);
        j += ",\"format\":" + quote(vf.file.format ? vf.file.format->keyword : "");
        j += ",\"type\":" + quote(type.name) + ",\"rule\":" + quote(rule);
        j += ",\"width\":" + std::to_string(layer.image.width);
        j += ",\"height\":" + std::to_string(layer.image.height);
        j += ",\"channels\":" + quoted_list(values.channels);
        j += ",\"semantic\":" + quote(semantic_of(visual, type.semantic));
        j += ",\"image\":" + quote(*image);
        j += ",\"caption\":" + quote(std::string(type.name) + ": " + std::string(legend(visual)));
        j += ",\"integer\":" + std::string(values.integer ? "true" : "false");
        j += ",\"values\":" + values.values;
        if (!values.stored.empty()) j += ",\"stored\":" + values.stored;
        layers.push_back(j + "}");
    }
    return layers;
}

// ---- samples ----

// The buffers whose `-` and `+` rules the page shows (when the samples hold their column):
// those the buffer-kind table gives a sample column and two different rules.
bool has_both_rules(fb::BufferId b) {
    const fb::BufferKind& kind = fb::buffer_kind(b);
    return kind.sampled && kind.minus != kind.plus;
}

std::string buffer_channels(fb::BufferId b, const fb::Plan& plan, int components) {
    using fb::BufferId;
    if (b == BufferId::kRgba) return quoted_list({"R", "G", "B", "A"});
    if (b == BufferId::kZ) return quoted_list({"Z"});
    if (b == BufferId::kN || b == BufferId::kM) return quoted_list({"X", "Y", "Z"});
    if (b == BufferId::kTag) return quoted_list({"tag"});
    if (fb::is_user_buffer(b))
        return quoted_list(
            channel_names(kind_of(plan.user[fb::user_index(b)].type).values, components));
    return quoted_list(generic_channels(components));
}

const fb::Plane* plane_of(const fb::FrameBufferSet& set, fb::BufferId b, fb::Interp mode) {
    for (const fb::Plane& p : set.planes())
        if (p.buffer == b && (p.mode == mode || b == fb::BufferId::kCoverage)) return &p;
    return nullptr;
}

// One rule's values over the window: {"rule", "channels", "integer", "values"}.
std::string rule_json(const std::string& rule, const std::string& channels, const fb::Plane& p,
                      int width, const fb::PixelRect& w) {
    std::vector<float> f;
    std::vector<std::uint32_t> u;
    for (int y = w.y0; y < w.y1; ++y)
        for (int x = w.x0; x < w.x1; ++x)
            for (int c = 0; c < p.components; ++c) {
                const std::size_t i = p.index(width, x, y) + static_cast<std::size_t>(c);
                if (p.integer)
                    u.push_back(p.labels[i]);
                else
                    f.push_back(p.values[i]);
            }
    return "{\"rule\":" + quote(rule) + ",\"channels\":" + channels +
           ",\"integer\":" + (p.integer ? "true" : "false") +
           ",\"values\":" + (p.integer ? array(u, "u32") : array(f, "f32")) + "}";
}

// Every rule the page shows, resolved again from the samples: `-` and `+` of every column,
// and coverage with its majority label when the samples hold labels and depths.
std::vector<std::string> rules_json(const fb::SampleFrame& frame) {
    const fb::Plan& own = frame.info.plan;
    const fb::PixelRect& w = frame.info.window;
    const int width = frame.info.width;
    fb::Plan both = own;
    bool labels = false, depths = false;
    for (const fb::SampleColumn& c : frame.columns) {
        labels = labels || c.buffer == fb::BufferId::kTag;
        depths = depths || c.buffer == fb::BufferId::kZ;
        if (!has_both_rules(c.buffer)) continue;
        const fb::Precision p =
            own[c.buffer].planned() ? own[c.buffer].precision : fb::Precision::kFloat;
        both.request(c.buffer, fb::Interp::kLast, p);
        both.request(c.buffer, fb::Interp::kInterpolate, p);
    }
    const fb::FrameBufferSet again = fb::resolve_samples(frame, both);
    std::vector<std::string> rules;
    for (const fb::SampleColumn& c : frame.columns) {
        if (!has_both_rules(c.buffer)) continue;
        for (const fb::Interp mode : {fb::Interp::kLast, fb::Interp::kInterpolate}) {
            const fb::Plane* p = plane_of(again, c.buffer, mode);
            if (!p) continue;
            const std::string rule =
                (mode == fb::Interp::kLast ? "-" : "+") + std::string(fb::buffer_name(c.buffer));
            rules.push_back(
                rule_json(rule, buffer_channels(c.buffer, both, p->components), *p, width, w));
        }
    }
    if (!labels || !depths) return rules;
    // Coverage and the majority label (the `-tag` of a plan with coverage: it follows the
    // majority object). The frame's own `-` rules change with coverage, so only these two
    // come from a second resolve when the frame has none.
    fb::Plan with_coverage = both;
    with_coverage.request(fb::BufferId::kCoverage, fb::Interp::kLast, fb::Precision::kFloat);
    const fb::FrameBufferSet covered = own.planned(fb::BufferId::kCoverage)
                                           ? fb::FrameBufferSet()
                                           : fb::resolve_samples(frame, with_coverage);
    const fb::FrameBufferSet& cov = own.planned(fb::BufferId::kCoverage) ? again : covered;
    if (const fb::Plane* p = plane_of(cov, fb::BufferId::kCoverage, fb::Interp::kLast))
        rules.push_back(rule_json("coverage", quoted_list({"coverage"}), *p, width, w));
    if (const fb::Plane* p = plane_of(cov, fb::BufferId::kTag, fb::Interp::kLast))
        rules.push_back(rule_json("majority", quoted_list({"label"}), *p, width, w));
    return rules;
}

std::string samples_json(const fb::SampleFrame& frame) {
    const fb::SampleFrameInfo& info = frame.info;
    const fb::PixelRect& w = info.window;
    const fb::PixelGrid& grid = frame.grid;
    const fb::SampleBlock& block = frame.block;
    // The window's samples in pixel order (rows from y0, x fastest), as the page indexes them.
    std::vector<std::uint32_t> first{0};
    std::vector<std::uint32_t> page_index(block.size(), 0);
    std::vector<float> xs, ys, times;
    std::map<fb::BufferId, std::vector<float>> floats;
    std::map<fb::BufferId, std::vector<std::uint32_t>> ints;
    for (int y = w.y0; y < w.y1; ++y)
        for (int x = w.x0; x < w.x1; ++x) {
            const std::size_t p = grid.index(x, y);
            for (std::uint32_t k = 0; k < grid.count[p]; ++k) {
                const std::size_t i = grid.begin[p] + k;
                page_index[i] = static_cast<std::uint32_t>(xs.size());
                xs.push_back(block.x(i));
                ys.push_back(block.y(i));
                times.push_back(block.time(i));
                for (const fb::SampleColumn& c : frame.columns) {
                    if (c.integer) {
                        ints[c.buffer].push_back(block.label(c.buffer, i));
                        continue;
                    }
                    const float* v = block.values(c.buffer, i);
                    floats[c.buffer].insert(floats[c.buffer].end(), v, v + c.components);
                }
            }
            first.push_back(static_cast<std::uint32_t>(xs.size()));
        }
    std::vector<std::string> columns, values;
    for (const fb::SampleColumn& c : frame.columns) {
        const std::string name = fb::column_name(c.buffer);
        columns.push_back("{\"name\":" + quote(name) +
                          ",\"components\":" + std::to_string(c.components) +
                          ",\"integer\":" + (c.integer ? "true" : "false") + "}");
        values.push_back(
            quote(name) + ":" +
            (c.integer ? array(ints[c.buffer], "u32") : array(floats[c.buffer], "f32")));
    }
    // Unsampled pixels: where their `-` and `+` values come from, found tile by tile as the
    // resolve found them.
    const std::size_t window_pixels =
        static_cast<std::size_t>(w.width()) * static_cast<std::size_t>(w.height());
    std::vector<std::int32_t> nearest(2 * window_pixels, -1);
    std::vector<float> corners(12 * window_pixels, 0.0f);
    for (const fb::PixelRect& t : frame.tiles) {
        const std::vector<fb::PadSource> sources =
            fb::pad_sources(grid, t, info.pad, info.width, info.height);
        for (int y = t.y0; y < t.y1; ++y)
            for (int x = t.x0; x < t.x1; ++x) {
                const fb::PadSource& source = sources[static_cast<std::size_t>(y - t.y0) *
                                                          static_cast<std::size_t>(t.width()) +
                                                      static_cast<std::size_t>(x - t.x0)];
                const std::size_t p =
                    static_cast<std::size_t>(y - w.y0) * static_cast<std::size_t>(w.width()) +
                    static_cast<std::size_t>(x - w.x0);
                nearest[2 * p] = source.nearest_x;
                nearest[2 * p + 1] = source.nearest_y;
                for (int k = 0; k < source.corner_count; ++k) {
                    const fb::PadSource::Corner& c = source.corners[static_cast<std::size_t>(k)];
                    float* out = &corners[12 * p + 3 * static_cast<std::size_t>(k)];
                    out[0] = static_cast<float>(c.x);
                    out[1] = static_cast<float>(c.y);
                    out[2] = static_cast<float>(c.weight);
                }
            }
    }
    // A filter wider than a pixel: each pixel's support, with the weights the resolve uses.
    const fb::PixelFilter filter(info.plan.filter);
    std::string support = "null";
    if (!filter.is_pixel_box()) {
        std::vector<std::uint32_t> sfirst{0}, ssample;
        std::vector<float> sweight;
        const int halo = filter.halo();
        for (int y = w.y0; y < w.y1; ++y)
            for (int x = w.x0; x < w.x1; ++x) {
                for (int qy = std::max(w.y0, y - halo); qy < std::min(w.y1, y + halo + 1); ++qy)
                    for (int qx = std::max(w.x0, x - halo); qx < std::min(w.x1, x + halo + 1);
                         ++qx) {
                        const std::size_t q = grid.index(qx, qy);
                        for (std::uint32_t k = 0; k < grid.count[q]; ++k) {
                            const std::size_t i = grid.begin[q] + k;
                            const float weight =
                                filter.weight_1d_x(block.x(i) - (static_cast<float>(x) + 0.5f)) *
                                filter.weight_1d_y(block.y(i) - (static_cast<float>(y) + 0.5f));
                            if (weight == 0.0f) continue;
                            ssample.push_back(page_index[i]);
                            sweight.push_back(weight);
                        }
                    }
                sfirst.push_back(static_cast<std::uint32_t>(ssample.size()));
            }
        support = "{\"first\":" + array(sfirst, "u32") + ",\"sample\":" + array(ssample, "u32") +
                  ",\"weight\":" + array(sweight, "f32") + "}";
    }
    const fb::FilterDesc& fd = info.plan.filter;
    std::string j = "{\"window\":[" + std::to_string(w.x0) + "," + std::to_string(w.y0) + "," +
                    std::to_string(w.x1) + "," + std::to_string(w.y1) + "]";
    j += ",\"filter\":{\"kind\":" + quote(fb::name_of(fd.kind)) + ",\"width\":" + number(fd.width) +
         ",\"height\":" + number(fd.height) +
         ",\"pixel_box\":" + (filter.is_pixel_box() ? "true" : "false") + "}";
    j += ",\"coupled\":" +
         std::string(info.plan.planned(fb::BufferId::kCoverage) ? "true" : "false");
    j += ",\"pad\":" + std::to_string(info.pad) + ",\"levels\":[" + std::to_string(info.min_level) +
         "," + std::to_string(info.max_level) + "]";
    j += ",\"columns\":" + list(columns);
    j += ",\"first\":" + array(first, "u32");
    j += ",\"x\":" + array(xs, "f32") + ",\"y\":" + array(ys, "f32") +
         ",\"time\":" + array(times, "f32");
    std::string value_map = "{";
    for (std::size_t i = 0; i < values.size(); ++i)
        value_map += (i ? "," : "") + values[i];
    j += ",\"values\":" + value_map + "}";
    j += ",\"rules\":" + list(rules_json(frame));
    j += ",\"nearest\":" + array(nearest, "i32") + ",\"corners\":" + array(corners, "f32");
    j += ",\"support\":" + support;
    return j + "}";
}

struct Group {
    std::string name;
    int width = 0, height = 0;
    std::vector<std::pair<std::size_t, std::string>> files;  // statement order, JSON
    std::string samples = "null";
};

}  // namespace

std::optional<std::string> view_json(const std::string& title, const std::string& command,
                                     const std::vector<ViewFile>& files,
                                     const std::vector<fb::SampleFrame>& frames,
                                     std::string& error) {
    std::vector<Group> groups;
    for (const fb::SampleFrame& f : frames) {
        Group g{f.info.name, f.info.width, f.info.height, {}, "null"};
        if (!f.info.window.empty()) g.samples = samples_json(f);
        groups.push_back(std::move(g));
    }
    const std::size_t framed = groups.size();
    for (const ViewFile& vf : files) {
        if (vf.file.layers.empty()) continue;
        const int w = vf.file.layers[0].image.width, h = vf.file.layers[0].image.height;
        Placed placed = place(vf.name, frames);
        // A file of another size than its frame's (a field) goes with the other files.
        if (placed.frame >= 0 && (groups[static_cast<std::size_t>(placed.frame)].width != w ||
                                  groups[static_cast<std::size_t>(placed.frame)].height != h))
            placed = {};
        std::size_t g = static_cast<std::size_t>(placed.frame);
        if (placed.frame < 0) {
            const auto it =
                std::find_if(groups.begin() + static_cast<std::ptrdiff_t>(framed), groups.end(),
                             [&](const Group& gr) { return gr.width == w && gr.height == h; });
            g = static_cast<std::size_t>(it - groups.begin());
            if (it == groups.end()) groups.push_back({"files", w, h, {}, "null"});
        }
        for (const output::ImageLayer& layer : vf.file.layers)
            if (layer.image.width != w || layer.image.height != h) {
                error = vf.name + ": layers of different sizes";
                return std::nullopt;
            }
        const std::optional<std::vector<std::string>> json = file_json(vf, placed, error);
        if (!json) return std::nullopt;
        for (const std::string& layer : *json)
            groups[g].files.emplace_back(placed.statement, layer);
    }
    // Several groups of other files: named by their size.
    if (groups.size() > framed + 1)
        for (std::size_t g = framed; g < groups.size(); ++g)
            groups[g].name =
                "files " + std::to_string(groups[g].width) + "x" + std::to_string(groups[g].height);
    std::vector<std::string> out;
    for (Group& g : groups) {
        // A frame's files in the order its statements wrote them; other files by name.
        std::stable_sort(g.files.begin(), g.files.end(),
                         [](const auto& a, const auto& b) { return a.first < b.first; });
        std::string files_json = "[";
        for (std::size_t i = 0; i < g.files.size(); ++i)
            files_json += (i ? "," : "") + g.files[i].second;
        out.push_back("{\"name\":" + quote(g.name) + ",\"width\":" + std::to_string(g.width) +
                      ",\"height\":" + std::to_string(g.height) + ",\"files\":" + files_json +
                      "],\"samples\":" + g.samples + "}");
    }
    return "{\"fbview\":1,\"title\":" + quote(title) + ",\"command\":" + quote(command) +
           ",\"groups\":" + list(out) + "}";
}

std::string view_page(const std::string& json) {
    std::string page(kFbviewTemplate);
    const std::size_t at = page.find(kDataLine);
    const std::string script =
        "<script id=\"fbview-data\" type=\"application/json\">" + json + "</script>";
    if (at == std::string::npos) return page + script;
    return page.replace(at, kDataLine.size(), script);
}

}  // namespace fbtrace::tools
