/* xyz — plain-text frame export for OVITO, VMD, ASE and MDAnalysis (src/io/xyz.c):
 * extended XYZ and LAMMPS text dump.  Conventions in docs/output.md. */
#ifndef TSIM_XYZ_H
#define TSIM_XYZ_H
#include "core/err.h"

/* Extended XYZ, one frame (appended when append != 0).  Columns: type (the type's name,
 * OVITO's Particle Type) x y z radius type_id (the 0-based species); comment line:
 * Lattice="L 0 0 δ L 0 0 0 L" (cell vectors a, b, c: the Lees–Edwards image lattice,
 * δ = offset wrapped into [-L/2, L/2)), Origin="0 0 0",
 * Properties=type:S:1:pos:R:3:radius:R:1:type_id:I:1, pbc="T T T", Time (s), Step, the
 * offset and the units.  species NULL -> 0; radius NULL -> no radius column; names[k]
 * (k < ntypes) the name of species k, NULL or missing -> "type<k>".  info (may be NULL):
 * one more key tsim_info="<info>" on the comment line (the provenance summary).
 * Positions: see tsim_write_xyz_ex below. */
int tsim_write_xyz(const char *path, int append, long step, double time, int n, const double *pos,
                   const int *species, const double *radius, const char *const *names, int ntypes,
                   double L, double le_offset, const char *info, tsim_err *e);
/* LAMMPS text dump, one frame: ITEM: UNITS "length:um time:s" (the first frame only,
 * append == 0), ITEM: TIME (s), ITEM: TIMESTEP (the step alone), NUMBER OF ATOMS,
 * BOX BOUNDS xy xz yz pp pp pp (xy = δ as above), ATOMS id type x y z [radius], with
 * id = 1..n and type = species + 1 (LAMMPS types start at 1).  names and info are
 * not written (LAMMPS's readers take no text there; the XYZ and H5MD carry both). */
int tsim_write_dump(const char *path, int append, long step, double time, int n, const double *pos,
                    const int *species, const double *radius, const char *const *names, int ntypes,
                    double L, double le_offset, const char *info, tsim_err *e);
/* Both write the positions wrapped into the sheared cell (x − δ·y/L, y, z in [0, L);
 * a shift by lattice vectors).  The _ex forms take flags: TSIM_TEXT_WRAP_BOX writes
 * them as given (the orthogonal box, tsim before 0.2); TSIM_DUMP_PLAIN (dump only)
 * leaves ITEM: UNITS and ITEM: TIME out, for MDAnalysis's DumpReader. */
enum { TSIM_TEXT_WRAP_BOX = 1, TSIM_DUMP_PLAIN = 2 };
int tsim_write_xyz_ex(const char *path, int append, long step, double time, int n, const double *pos,
                      const int *species, const double *radius, const char *const *names, int ntypes,
                      double L, double le_offset, const char *info, int flags, tsim_err *e);
int tsim_write_dump_ex(const char *path, int append, long step, double time, int n, const double *pos,
                       const int *species, const double *radius, const char *const *names, int ntypes,
                       double L, double le_offset, const char *info, int flags, tsim_err *e);
/* The Lees–Edwards offset d as the tilt of the image lattice, wrapped into [-L/2, L/2)
 * (never -0): the box of the XYZ, dump and H5MD (box/edges) files. */
double tsim_le_tilt(double d, double L);
#endif
