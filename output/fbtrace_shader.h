/* fbtrace output shader ABI (plain C): what a shared library exports so that a scene's
 * `link "lib.so"` statement can make its output shaders available (DESIGN.md "The output
 * shader ABI", mental ray manual 1.27).
 *
 * A library exports one function, FB_SHADER_ENTRY_NAME, of type FbShaderEntry. fbtrace calls
 * it with its own ABI version; the library returns a table describing its shaders (or NULL if
 * it cannot serve that host). Nothing crosses the boundary but these POD structures, plain
 * function pointers and return codes: a shader must not throw, longjmp or exit.
 *
 * Buffers are passed as views of fbtrace's resolved frame buffers: row 0 is the BOTTOM row, as
 * in mental ray; components are interleaved; float32 everywhere except labels (uint32). Colour
 * is premultiplied by alpha. A shader may read and change every buffer; later output
 * statements see the changes. */
#ifndef FBTRACE_SHADER_H
#define FBTRACE_SHADER_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* The ABI version this header describes. A library built against another version is refused
 * with a message naming both. */
#define FB_SHADER_ABI_VERSION 1

/* The name of the entry point a library exports. */
#define FB_SHADER_ENTRY_NAME "fbtrace_shader_library"

/* Return codes of a shader's run function. */
typedef enum FbStatus {
    FB_STATUS_OK = 0,
    FB_STATUS_ERROR = 1,  /* the shader failed; it has reported why */
    FB_STATUS_ABORTED = 2 /* the host asked to abort (FbHost.should_abort) */
} FbStatus;

/* Severities of FbHost.report. */
typedef enum FbSeverity {
    FB_SEVERITY_INFO = 0,
    FB_SEVERITY_WARNING = 1,
    FB_SEVERITY_ERROR = 2
} FbSeverity;

/* Frame buffer kinds (fbtrace's buffer table order). */
typedef enum FbBufferKind {
    FB_BUFFER_RGBA = 0,
    FB_BUFFER_Z = 1,   /* positive depth along the view axis; 0 = no hit (infinitely far) */
    FB_BUFFER_N = 2,   /* unit normal, world space; (0,0,0) = no hit */
    FB_BUFFER_M = 3,   /* world-space motion over the motion interval 0..1 */
    FB_BUFFER_TAG = 4, /* uint32 label; 0 = no hit */
    FB_BUFFER_COVERAGE = 5,
    FB_BUFFER_USER0 = 6, /* fb0; fbN is FB_BUFFER_USER0 + N, N = 0..7 */
    /* Cryptomatte layers (fbtrace): float32 (id, coverage) pairs, most coverage first; the id
       is the float whose bits are the name's MurmurHash3 (docs/compositing.md). */
    FB_BUFFER_CRYPTO_OBJECT = 14,
    FB_BUFFER_CRYPTO_MATERIAL = 15,
    FB_BUFFER_CRYPTO_LABEL = 16,
    /* Deep samples (fbtrace): float32 records: per pixel a count n (at most 8), then n records
       of R G B A Z ZBack id label (the label's uint32 bits), front to back; a shader that
       changes them keeps that layout (docs/compositing.md). */
    FB_BUFFER_DEEP = 17
} FbBufferKind;

/* Component storage of a buffer view. */
typedef enum FbComponent { FB_COMPONENT_FLOAT32 = 0, FB_COMPONENT_UINT32 = 1 } FbComponent;

/* One resolved frame buffer. */
typedef struct FbImage {
    int32_t kind;        /* FbBufferKind */
    int32_t interpolate; /* 1: resolved with `+`, 0: with `-` */
    int32_t component;   /* FbComponent */
    int32_t components;  /* per pixel: rgba 4, z 1, n 3, m 3, tag 1, coverage 1, fbN by type */
    int32_t width;
    int32_t height;
    ptrdiff_t pixel_stride; /* bytes from one pixel to the next in a row */
    ptrdiff_t row_stride;   /* bytes from row y to row y + 1 (row 0 is the bottom row) */
    void* data;             /* pixel (0, 0), component 0 */
    const char* data_type;  /* fbN: its declared type ("rgba_fp", ...); others: NULL */
    const char* content;    /* fbN: its content ("albedo", ...); others: NULL */
} FbImage;

/* Every buffer of the frame, and which of them the statement's own type list names. */
typedef struct FbImages {
    int32_t count;
    FbImage* images;
    int32_t target_count;   /* the statement's type list, in its order ... */
    const int32_t* targets; /* ... as indices into images */
} FbImages;

/* Parameter types. Arrays hold at most FB_PARAM_MAX_VALUES numbers. */
typedef enum FbParamType {
    FB_PARAM_SCALAR = 0,  /* 1 number */
    FB_PARAM_INTEGER = 1, /* 1 number, integral */
    FB_PARAM_BOOLEAN = 2, /* on/off, true/false, 0/1 */
    FB_PARAM_COLOR = 3,   /* 3 or 4 numbers (alpha defaults to 1) */
    FB_PARAM_VECTOR = 4,  /* 3 numbers */
    FB_PARAM_STRING = 5,
    FB_PARAM_INTEGER_ARRAY = 6 /* [ i, j, ... ] */
} FbParamType;

#define FB_PARAM_MAX_VALUES 16

/* A parameter a shader declares, with its default. */
typedef struct FbParamDecl {
    const char* name;
    int32_t type;                         /* FbParamType */
    double defaults[FB_PARAM_MAX_VALUES]; /* numbers (booleans 0/1) */
    int32_t default_count;                /* arrays: how many defaults */
    const char* default_string;           /* strings */
    const char* description;
} FbParamDecl;

/* A parameter's value for one run: every declared parameter, in declaration order, with the
 * scene's value or the default. */
typedef struct FbParam {
    const char* name;
    int32_t type;
    double values[FB_PARAM_MAX_VALUES];
    int32_t count; /* numbers given (arrays); scalar types: their component count */
    const char* string;
} FbParam;

typedef struct FbParams {
    int32_t count;
    const FbParam* params;
} FbParams;

/* The camera that rendered the frame, for shaders working in raster space. Raster x 0..width
 * spans the film's -aperture/2 .. +aperture/2 (shifted by offset pixels), y likewise with the
 * film height aperture/aspect. A camera-space point (x, y, -d) of depth d projects to film
 * (x, y) * focal / d (perspective) or (x, y) (orthographic). */
typedef struct FbCamera {
    double world_from_camera[16]; /* column-major, column vectors: p_world = M * p_camera */
    double camera_from_world[16];
    double focal;
    double aperture;
    double aspect;
    double offset_x, offset_y;
    int32_t orthographic;
    int32_t width, height;
} FbCamera;

/* What fbtrace offers a running shader. */
typedef struct FbHost {
    int32_t abi_version; /* the host's FB_SHADER_ABI_VERSION */
    void* context;       /* pass back to the callbacks */
    /* Report a message (shown with the statement's location and the shader's name). */
    void (*report)(void* context, int32_t severity, const char* message);
    /* Non-zero when the shader should stop early and return FB_STATUS_ABORTED. */
    int32_t (*should_abort)(void* context);
    const FbCamera* camera;
    int32_t frame; /* the camera's frame number */
} FbHost;

typedef int32_t (*FbShaderRun)(const FbHost* host, FbImages* images, const FbParams* params);

/* One shader of a library. */
typedef struct FbShaderDesc {
    const char* name;
    const char* buffers; /* the buffers it needs, a type list such as "+rgba,-z" (may be "") */
    const char* description;
    int32_t param_count;
    const FbParamDecl* params;
    FbShaderRun run;
} FbShaderDesc;

/* What the entry point returns. */
typedef struct FbShaderLibrary {
    int32_t abi_version; /* FB_SHADER_ABI_VERSION the library was built against */
    const char* name;
    int32_t shader_count;
    const FbShaderDesc* shaders;
} FbShaderLibrary;

typedef const FbShaderLibrary* (*FbShaderEntry)(int32_t host_abi_version);

/* Helpers for shader code. */

/* The first image of `kind` (interpolate -1: either mode), or NULL. */
static inline FbImage* fb_find_image(FbImages* images, int32_t kind, int32_t interpolate) {
    for (int32_t i = 0; i < images->count; ++i) {
        FbImage* im = &images->images[i];
        if (im->kind == kind && (interpolate < 0 || im->interpolate == interpolate)) return im;
    }
    return NULL;
}

/* Pixel (x, y) of a float image (y = 0 bottom row). */
static inline float* fb_pixel_f(const FbImage* im, int32_t x, int32_t y) {
    return (float*)((char*)im->data + (ptrdiff_t)y * im->row_stride +
                    (ptrdiff_t)x * im->pixel_stride);
}

/* Pixel (x, y) of a label image. */
static inline uint32_t* fb_pixel_u(const FbImage* im, int32_t x, int32_t y) {
    return (uint32_t*)((char*)im->data + (ptrdiff_t)y * im->row_stride +
                       (ptrdiff_t)x * im->pixel_stride);
}

/* The parameter called `name`, or NULL. */
static inline const FbParam* fb_param(const FbParams* params, const char* name) {
    for (int32_t i = 0; i < params->count; ++i) {
        const char* a = params->params[i].name;
        const char* b = name;
        while (*a && *a == *b)
            ++a, ++b;
        if (*a == *b) return &params->params[i];
    }
    return NULL;
}

#ifdef __cplusplus
}
#endif

#endif /* FBTRACE_SHADER_H */
