// libfbtrace_oiio.so's one exported symbol: the table of its OpenImageIO-backed writers,
// readers and layouts (oiio_module.h).
//
// The module carries its own hidden copies of the fbtrace_base, framebuffers, byte-sink and
// naming code it calls (-fvisibility=hidden, --exclude-libs) rather than resolving them from
// the executable: each executable holds only the parts of its static libraries it calls itself
// (fbinfo converts no halves), and exporting every symbol of every tool (-rdynamic) would slow
// their start-up. Two copies are harmless here: that code keeps no mutable global state (its
// tables are const function-local statics), and what crosses the boundary (TypedImage,
// ByteSink, std::string) has one layout, both sides built from one tree by one compiler and
// sharing one libstdc++.
#include "output/formats/oiio_module.h"

extern "C" __attribute__((visibility("default"))) const fbtrace::output::OiioModule*
fbtrace_oiio_module() {
    static const fbtrace::output::OiioModule kModule = [] {
        fbtrace::output::OiioModule m;
        fbtrace::output::add_oiio_entries(m);
        fbtrace::output::add_exr_entries(m);
        return m;
    }();
    return &kModule;
}
