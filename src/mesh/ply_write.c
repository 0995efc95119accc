/*
 * PLY writer: the mesh with optional per-vertex scalars and colours.
 *
 * Layout: element vertex with `double x y z`, one `double NAME` per scalar, then
 * `uchar red green blue` when colours are given; element face with
 * `list uchar int vertex_indices` (uint for meshes past 2^31 vertices). Binary bodies
 * are little-endian, encoded byte by byte whatever the host; ASCII bodies print doubles
 * with "%.17g", so that reading them back gives the same bits.
 * The file goes through geob_out (core/file.c): written beside the target and renamed
 * over it only once complete, so a failed write leaves an old file at PATH as it was.
 * Cost: O(V (1 + n_scalars) + F) time; the output buffer of geob_out.
 */
#include "mesh/mesh.h"

#include <string.h>

static const geob_ply_options ply_defaults = {
    .struct_size = sizeof(geob_ply_options),
    .ascii = 0,
    .n_scalars = 0,
    .scalar_names = NULL,
    .scalars = NULL,
    .rgb = NULL,
    .comment = NULL,
};

GEOB_DEFINE_OPTIONS_INIT(geob_ply_options_init_sized, geob_ply_options, ply_defaults)

/* A property name geobound writes: [A-Za-z0-9_]+, not one of its own. */
static geob_status ply_check_scalar_name(const geob_ply_options *o, size_t k)
{
    const char *name = o->scalar_names[k];
    if (!name)
        return geob_fail(GEOB_EINVAL, "ply options: scalar_names[%zu] is NULL", k);
    if (!*name)
        return geob_fail(GEOB_EINVAL, "ply options: scalar_names[%zu] is empty", k);
    for (const char *c = name; *c; c++) {
        bool ok = (*c >= 'a' && *c <= 'z') || (*c >= 'A' && *c <= 'Z') ||
                  (*c >= '0' && *c <= '9') || *c == '_';
        if (!ok)
            return geob_fail(GEOB_EINVAL,
                             "ply options: scalar_names[%zu] = \"%.64s\" has a "
                             "character outside [A-Za-z0-9_]",
                             k, name);
    }
    static const char *const reserved[] = {"x", "y", "z", "red", "green", "blue"};
    for (size_t r = 0; r < sizeof reserved / sizeof *reserved; r++)
        if (strcmp(name, reserved[r]) == 0)
            return geob_fail(GEOB_EINVAL,
                             "ply options: scalar_names[%zu] = \"%s\" is taken "
                             "(x y z red green blue are written by geobound)",
                             k, name);
    for (size_t j = 0; j < k; j++)
        if (strcmp(name, o->scalar_names[j]) == 0)
            return geob_fail(GEOB_EINVAL,
                             "ply options: scalar_names[%zu] = \"%.64s\" repeats "
                             "scalar_names[%zu]",
                             k, name, j);
    return GEOB_OK;
}

static geob_status ply_check_options(const geob_ply_options *o, size_t n_verts)
{
    if (o->n_scalars && !o->scalar_names)
        return geob_fail(GEOB_EINVAL, "ply options: n_scalars = %zu but scalar_names is NULL",
                         o->n_scalars);
    if (o->n_scalars && !o->scalars)
        return geob_fail(GEOB_EINVAL, "ply options: n_scalars = %zu but scalars is NULL",
                         o->n_scalars);
    for (size_t k = 0; k < o->n_scalars; k++) {
        geob_status st = ply_check_scalar_name(o, k);
        if (st)
            return st;
        if (n_verts && !o->scalars[k])
            return geob_fail(GEOB_EINVAL, "ply options: scalars[%zu] (\"%s\") is NULL", k,
                             o->scalar_names[k]);
    }
    if (o->comment && strpbrk(o->comment, "\r\n"))
        return geob_fail(GEOB_EINVAL, "ply options: comment has a line break; it must be one "
                                      "line");
    return GEOB_OK;
}

static void ply_write_header(geob_out *out, const geob_mesh *mesh, const geob_ply_options *o)
{
    geob_out_printf(out, "ply\nformat %s 1.0\n", o->ascii ? "ascii" : "binary_little_endian");
    if (o->comment) {
        geob_out_printf(out, "comment ");
        geob_out_bytes(out, o->comment, strlen(o->comment)); /* any length */
        geob_out_printf(out, "\n");
    }
    geob_out_printf(out,
                    "element vertex %zu\nproperty double x\nproperty double y\n"
                    "property double z\n",
                    mesh->n_verts);
    for (size_t k = 0; k < o->n_scalars; k++) {
        geob_out_printf(out, "property double ");
        geob_out_bytes(out, o->scalar_names[k], strlen(o->scalar_names[k]));
        geob_out_printf(out, "\n");
    }
    if (o->rgb)
        geob_out_printf(out, "property uchar red\nproperty uchar green\nproperty uchar blue\n");
    geob_out_printf(out, "element face %zu\nproperty list uchar %s vertex_indices\nend_header\n",
                    mesh->n_faces, mesh->n_verts > INT32_MAX ? "uint" : "int");
}

static void ply_write_body(geob_out *out, const geob_mesh *mesh, const geob_ply_options *o)
{
    for (size_t v = 0; v < mesh->n_verts && !out->failed; v++) {
        const double *p = mesh->xyz + 3 * v;
        if (o->ascii) {
            geob_out_printf(out, "%.17g %.17g %.17g", p[0], p[1], p[2]);
            for (size_t k = 0; k < o->n_scalars; k++)
                geob_out_printf(out, " %.17g", o->scalars[k][v]);
            if (o->rgb)
                geob_out_printf(out, " %u %u %u", o->rgb[3 * v], o->rgb[3 * v + 1],
                                o->rgb[3 * v + 2]);
            geob_out_printf(out, "\n");
        } else {
            for (int k = 0; k < 3; k++)
                geob_out_double(out, p[k]);
            for (size_t k = 0; k < o->n_scalars; k++)
                geob_out_double(out, o->scalars[k][v]);
            if (o->rgb)
                for (int k = 0; k < 3; k++)
                    geob_out_le(out, o->rgb[3 * v + k], 1);
        }
    }
    for (size_t f = 0; f < mesh->n_faces && !out->failed; f++) {
        const geob_id *t = mesh->faces + 3 * f;
        if (o->ascii) {
            geob_out_printf(out, "3 %u %u %u\n", t[0], t[1], t[2]);
        } else {
            geob_out_le(out, 3, 1);
            for (int k = 0; k < 3; k++)
                geob_out_le(out, t[k], 4);
        }
    }
}

/* The caller's options, defaults filled in and checked against the mesh. */
static geob_status take_ply_options(const geob_mesh *mesh, const geob_ply_options *options,
                                    geob_ply_options *o)
{
    geob_status st = geob_options_take(o, sizeof *o, &ply_defaults, options, "ply options");
    return st ? st : ply_check_options(o, mesh->n_verts);
}

/* The mesh as PLY into the file at path, or into the caller's stream `into`. */
static geob_status write_ply(const geob_mesh *mesh, const char *path, geob_out *into,
                             const geob_ply_options *options)
{
    geob_ply_options o;
    geob_status st = take_ply_options(mesh, options, &o);
    if (st)
        return st;
    geob_out own, *out = into ? into : &own;
    if (!into && (st = geob_out_open(&own, path)))
        return st;
    ply_write_header(out, mesh, &o);
    ply_write_body(out, mesh, &o);
    /* a file of its own reports the first write error, if any; a stream's errors show at
     * its finish */
    return into ? GEOB_OK : geob_out_commit(&own);
}

geob_status geob_mesh_write_ply(const geob_mesh *mesh, const char *path,
                                const geob_ply_options *options)
{
    if (!mesh || !path)
        return geob_fail(GEOB_EINVAL, "geob_mesh_write_ply: %s is NULL", mesh ? "path" : "mesh");
    return write_ply(mesh, path, NULL, options);
}

geob_status geob_mesh_write_ply_to(const geob_mesh *mesh, geob_output *out,
                                   const geob_ply_options *options)
{
    if (!mesh || !out)
        return geob_fail(GEOB_EINVAL, "geob_mesh_write_ply_to: %s is NULL", mesh ? "out" : "mesh");
    return write_ply(mesh, NULL, geob_output_stream(out), options);
}
