-- LuaRocks spec for the Lua C module tsim.so (the engine, its binding and the Lua
-- layer, all in one file).  From the source tree:
--   luarocks --lua-version=5.4 make      (Debian's luarocks defaults to Lua 5.1)
-- builds build/tsim.so with the project's Makefile (pkg-config for Lua 5.4, GSL and
-- HDF5: Debian's liblua5.4-dev, libgsl-dev, libhdf5-dev; scripts/install-deps.sh)
-- and installs it into the rocks tree's C module directory, so that
--   lua5.4 -e 'local tsim = require "tsim"'
-- works.  The tsim program, libtsim, headers, docs and the Python reader into Python's
-- path: `make install` (docs/embedding.md).
rockspec_format = "3.0"
package = "tsim"
version = "0.1.0-1"
source = {
   -- luarocks make builds the folder it runs in; this url is only read by `luarocks
   -- build`/`pack` from a published source, which the project does not have yet.
   url = "git+file://./",
   tag = "v0.1.0",
}
description = {
   summary = "Shear rheology of 3D model tissues: a C11 engine with a Lua 5.4 API",
   detailed = [[
tsim simulates tissues of soft, polydisperse, active cells under simple shear with
Lees-Edwards boundaries (Hertz contacts, overdamped active dynamics), and analyses
their yielding and non-affine motion.  require "tsim" gives the same table as the
global `tsim` of the tsim program (docs/api.md).]],
   license = "unspecified",
}
dependencies = {
   "lua >= 5.4, < 5.5",
}
build = {
   type = "command",
   -- the Makefile's own flags (-O3 -ffp-contract=off, the portable baseline with the
   -- kernels chosen at run time: docs/architecture.md "Kernels"): results are bitwise
   -- those of the tsim program built from the same tree, on every CPU
   build_command = "$(MAKE) build/tsim.so",
   install = {
      lib = { tsim = "build/tsim.so" },
   },
   -- the Python reader (docs/output.md): python/tsim_h5.py in the rock's directory,
   -- PYTHONPATH="$(luarocks --lua-version=5.4 show --rock-dir tsim)/python"
   copy_directories = { "docs", "python" },
}
