/* xyz — plain-text frame export for OVITO, VMD, ASE and MDAnalysis (src/io/xyz.c):
 * extended XYZ and LAMMPS text dump.  Conventions in docs/output.md. */
#ifndef TSIM_XYZ_H
#define TSIM_XYZ_H
#include "core/err.h"

/* Extended XYZ, one frame (appended when append != 0).  Columns: species x y z radius;
 * comment line: Lattice="L 0 0 δ L 0 0 0 L" (cell vectors a, b, c: the Lees–Edwards
 * image lattice, δ = offset wrapped into [-L/2, L/2)), Origin="0 0 0",
 * Properties=species:I:1:pos:R:3:radius:R:1, pbc="T T T", Time (s), Step, strain and
 * the units.  species NULL -> 0; radius NULL -> no radius column. */
int tsim_write_xyz(const char *path, int append, long step, double time, int n, const double *pos,
                   const int *species, const double *radius, double L, double le_offset,
                   tsim_err *e);
/* LAMMPS text dump, one frame: ITEM: TIMESTEP, NUMBER OF ATOMS,
 * BOX BOUNDS xy xz yz pp pp pp (xy = δ as above), ATOMS id type x y z [radius], with
 * id = 1..n and type = species + 1 (LAMMPS types start at 1).  time is not written
 * (no ITEM: TIME block, which some readers reject); it is accepted for symmetry. */
int tsim_write_dump(const char *path, int append, long step, double time, int n, const double *pos,
                    const int *species, const double *radius, double L, double le_offset,
                    tsim_err *e);
#endif
