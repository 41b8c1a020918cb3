-- test_cli — the tsim executable, the prompt, signals, the Lua module and the
-- embedding of lua/.  Runs tsim (and lua5.4, cc, python3) as subprocesses.
local T = require "check"

local B = os.getenv("TSIM_TEST_BUILD") or "build"
local readfile, writefile, q, run = T.readfile, T.writefile, T.q, T.capture
local ROOT = run("pwd"):gsub("\n$", "")
local TSIM = B:sub(1, 1) == "/" and B .. "/tsim" or ROOT .. "/" .. B .. "/tsim"
local TMP = run("mktemp -d"):gsub("\n$", "")
T.ok(TMP ~= "" and readfile(TSIM) ~= nil, "setup: tsim binary and a temporary folder", TSIM)

-- Run a shell command; returns stdout, stderr, exit status (128+n if killed).
local function sh(cmd, input)
  local inp = ""
  if input then
    writefile(TMP .. "/stdin", input)
    inp = " <" .. q(TMP .. "/stdin")
  end
  local ok, how, code = os.execute("( " .. cmd .. " )" .. inp .. " >" .. q(TMP .. "/out")
                                   .. " 2>" .. q(TMP .. "/err"))
  if how == "signal" then code = 128 + code end
  return readfile(TMP .. "/out") or "", readfile(TMP .. "/err") or "", code
end
local function tsim(args, input) return sh(q(TSIM) .. " " .. args, input) end
local function has(cmd) return os.execute("command -v " .. cmd .. " >/dev/null 2>&1") end

-- A sanitizer build (make asan): lua5.4 must preload the sanitizer runtimes to load
-- tsim.so, and whatever we link from the build's objects needs -fsanitize.
local SAN_PRELOAD, SAN_FLAGS = "", ""
do
  local libs = {}
  for path in run("ldd " .. q(TSIM) .. " 2>/dev/null"):gmatch("=> (%S*lib[a-z]*san%.so[.%d]*)") do
    libs[#libs + 1] = path
  end
  if #libs > 0 then
    SAN_PRELOAD = "ASAN_OPTIONS=detect_leaks=0 LD_PRELOAD=" .. q(table.concat(libs, " ")) .. " "
    SAN_FLAGS = " -fsanitize=address,undefined"
  end
end

-- version and help ----------------------------------------------------------
local version = readfile(ROOT .. "/VERSION")
version = version and version:match("^%s*(%S+)") or "0.0.0"
do
  local out, _, rc = tsim("--version")
  T.ok(rc == 0 and out:find("tsim " .. version, 1, true), "--version prints the version",
       out .. " rc=" .. rc)
  T.ok(tsim("-v") == out, "-v is --version")
  T.ok(tsim("-e 'io.write(tsim.version)'") == version, "tsim.version is the VERSION file")
  local hout, _, hrc = tsim("--help")
  T.ok(hrc == 0 and hout:find("usage:", 1, true) and hout:find("-e chunk", 1, true)
       and hout:find("docs/cli.md", 1, true), "--help: usage, options, where the docs are", hout)
  local _, herr, brc = tsim("--frobnicate")
  T.ok(brc ~= 0 and herr:find("unrecognized option '--frobnicate'", 1, true)
       and herr:find("usage:", 1, true), "an unknown option: usage on stderr, non-zero", herr)
  local _, eerr, erc = tsim("-e")
  T.ok(erc ~= 0 and eerr:find("needs an argument", 1, true), "-e without its chunk", eerr)
end

-- -e, scripts, arguments, errors ---------------------------------------------
do
  local out, err, rc = tsim("-e 'print(1+1)'")
  T.ok(out == "2\n" and rc == 0, "-e 'print(1+1)' prints 2", out .. err)
  out = tsim("-e 'io.write(1)' -e 'io.write(2)'")
  T.ok(out == "12", "several -e run in order", out)
  out = tsim("'-eio.write(3)'")
  T.ok(out == "3", "-e glued to its chunk", out)

  writefile(TMP .. "/args.lua", [[
local a, b = ...
print(arg[0], arg[1], arg[2], #arg, a, b, select('#', ...), type(arg[-1]))
print(type(tsim), tsim == require "tsim")
]])
  out, err, rc = tsim(q(TMP .. "/args.lua") .. " one 'two words'")
  T.ok(rc == 0 and out == TMP .. "/args.lua\tone\ttwo words\t2\tone\ttwo words\t2\tstring\n"
       .. "table\ttrue\n", "a script gets arg[0..n] and ...; tsim is a global", out .. err)
  out = tsim("-- " .. q(TMP .. "/args.lua") .. " -x")
  T.ok(out:find("\t-x\tnil\t1\t-x\tnil\t1\t", 1, true), "-- ends the options; later '-x' is an argument", out)
  out = tsim("- a b", "print(arg[0], ...)")
  T.ok(out == "-\ta\tb\n", "tsim - runs stdin with arguments", out)

  writefile(TMP .. "/boom.lua", "local x = 1\n\nlocal function f()\n  error('boom here')\nend\nf()\n")
  out, err, rc = tsim(q(TMP .. "/boom.lua"))
  T.ok(rc == 1, "a script error exits with status 1", "rc=" .. rc)
  T.ok(err:find("boom.lua:4: boom here", 1, true), "the error has file:line: message", err)
  T.ok(err:find("stack traceback:", 1, true) and err:find("boom.lua:6: in main chunk", 1, true),
       "the error has a traceback", err)
  _, err, rc = tsim(q(TMP .. "/nonexistent.lua"))
  T.ok(rc == 1 and err:find("cannot open", 1, true), "a missing script is reported", err)
  writefile(TMP .. "/syntax.lua", "x = = 1\n")
  _, err, rc = tsim(q(TMP .. "/syntax.lua"))
  T.ok(rc == 1 and err:find("syntax.lua:1:", 1, true), "a syntax error names file:line", err)
  _, _, rc = tsim("-e 'os.exit(3)'")
  T.ok(rc == 3, "os.exit(3) exits with 3", "rc=" .. rc)
  _, err, rc = tsim("-e 'error({})'")
  T.ok(rc == 1 and err:find("error object is a table value", 1, true), "a non-string error", err)
  _, err, rc = tsim("-e 'error(setmetatable({}, {__tostring = function() return \"custom\" end}))'")
  T.ok(rc == 1 and err:find("custom", 1, true), "an error object with __tostring", err)
end

-- runs from any folder; environment -------------------------------------------
do
  local out = sh("cd / && " .. q(TSIM) .. " -e 'io.write(tsim.version)'")
  T.ok(out == version, "tsim runs from another folder", out)
  writefile(TMP .. "/mymod.lua", "return { answer = 42 }\n")
  out = sh("LUA_PATH=" .. q(TMP .. "/?.lua") .. " " .. q(TSIM) .. " -e 'print(require(\"mymod\").answer)'")
  T.ok(out == "42\n", "LUA_PATH is used", out)
  out = sh("LUA_PATH=" .. q(TMP .. "/?.lua") .. " " .. q(TSIM) .. " -l mymod -e 'print(mymod.answer)'")
  T.ok(out == "42\n", "-l requires a module into a global", out)
  out = sh("LUA_PATH=" .. q(TMP .. "/?.lua") .. " " .. q(TSIM) .. " -l m=mymod -e 'print(m.answer)'")
  T.ok(out == "42\n", "-l g=mod", out)
  out = sh("LUA_INIT='X = 7' " .. q(TSIM) .. " -e 'print(X)'")
  T.ok(out == "7\n", "LUA_INIT runs first", out)
  writefile(TMP .. "/init.lua", "Y = 8\n")
  out = sh("LUA_INIT=@" .. q(TMP .. "/init.lua") .. " " .. q(TSIM) .. " -e 'print(Y)'")
  T.ok(out == "8\n", "LUA_INIT=@file", out)
  out = sh("LUA_INIT='X = 7' " .. q(TSIM) .. " -E -e 'print(X)'")
  T.ok(out == "nil\n", "-E ignores LUA_INIT", out)
end

-- the prompt fed through stdin ----------------------------------------------------
do
  local input = "1+2\n=3*3\n'a', 'b'\nfor i = 1, 3 do\n  print(i * 10)\nend\n"
             .. "local t = {1, 2}\nprint(#t)\nerror('oops')\nprint('after')\nfunction f(\n"
  local out, err, rc = tsim("-i", input)
  T.ok(out:find("\n3\n9\na\tb\n10\n20\n30\n", 1, true), "prompt (stdin): expressions, =expr, "
       .. "a multi-line for loop", out)
  T.ok(out:find("\n0\nafter\n", 1, true) == nil and out:find("after\n", 1, true),
       "prompt (stdin): each line is a chunk, so a local does not survive", out)
  T.ok(err:find("stdin:1: oops", 1, true), "prompt (stdin): an error is reported, the session goes on", err)
  T.ok(err:find("expected near <eof>", 1, true) and rc == 0,
       "prompt (stdin): an unfinished statement at the end is reported", err .. " rc=" .. rc)
  out = tsim("", "for i = 1, 2 do\n  io.write(i, ' ')\nend\nprint(tsim.version)\n")
  T.ok(out == "1 2 " .. version .. "\n", "tsim with stdin not a terminal runs stdin as a script", out)
  out = tsim("", "1+2\n")
  T.ok(select(3, tsim("", "1+2\n")) == 1, "... as a script: a bare expression is a syntax error", out)
  out = tsim("-i -e 'x = 5'", "x\n")
  T.ok(out:find("\n5\n", 1, true), "-i after -e: the prompt sees the chunk's globals", out)
end

-- what the prompt prints (lua/repl.lua, lua/help.lua) ------------------------------
do
  local input = table.concat({
    "{b = {2, 3}, a = 1, s = 'x'}",
    "t = tsim.tissue{ n = 20, seed = 2 }",
    "t:stress()",
    "t",
    "help()",
    "help \"shear\"",
    "help(tsim.tissue)",
    "help",
    "t:shear{ rte = 1e-3, strain = 0.1 }",
    "tsim.tissue{ n = 10, phi = 2 }",
    "print('still here')",
  }, "\n") .. "\n"
  local out, err, rc = tsim("-i", input)
  T.ok(out:find('\n{a = 1, b = {2, 3}, s = "x"}\n', 1, true), "prompt: a table prints with its fields", out:sub(1, 300))
  T.ok(out:find("\n{xx = [-%d.e]+, yy = [-%d.e]+, zz = [-%d.e]+, xy = [-%d.e]+, xz = [-%d.e]+, yz = [-%d.e]+}\n"),
       "prompt: t:stress() prints the tensor in order", out:sub(1, 400))
  T.ok(out:find("\ntissue: 20 cells", 1, true), "prompt: a tissue prints with its size", out:sub(1, 400))
  T.ok(out:find("Tissues (docs/api.md)", 1, true) and out:find("tsim.tissue", 1, true)
       and out:find("t:shear", 1, true) and out:find("tsim.sweep", 1, true), "prompt: help() lists the API")
  T.ok(out:find("\nt:shear{ rate, strain", 1, true) and out:find("Simple shear at constant rate", 1, true),
       "prompt: help \"shear\" shows the documentation of t:shear (docs/api.md)")
  T.ok(out:find("\ntsim.tissue{ n, phi", 1, true) and out:find("packing fraction", 1, true),
       "prompt: help(tsim.tissue) shows its fields")
  T.ok(out:find("help() lists the API", 1, true), "prompt: help alone says how to use it")
  T.ok(err:find("stdin:1: tissue:shear: unknown field 'rte' (did you mean 'rate'?)", 1, true),
       "prompt: an option error names stdin:1", err)
  T.ok(err:find("stdin:1: tsim.tissue: field 'phi' must be in (0, 1), got 2", 1, true),
       "prompt: an error of the C binding names stdin:1", err)
  T.ok(not err:find("traceback", 1, true) and not err:find("lua/", 1, true) and not err:find("\t", 1, true),
       "prompt: errors without a traceback into lua/*.lua", err)
  T.ok(out:find("still here", 1, true) and rc == 0, "prompt: the session goes on after errors", "rc=" .. rc)
  -- a script still gets the traceback
  local _, serr = tsim("-e 't = tsim.tissue{ n = 10 }; t:shear{ rte = 1 }'")
  T.ok(serr:find("stack traceback:", 1, true), "a script's error keeps its traceback", serr)
end

-- the prompt on a pseudo-terminal -------------------------------------------------
if has("python3") then
  writefile(TMP .. "/pty_repl.py", [==[
import os, pty, select, signal, sys, time
tsim, histfile = sys.argv[1], sys.argv[2]
# steps: ("w", text) writes; ("e", text) waits (up to 5 s) until text appears in
# the output since the last write; ("sig", n) sends a signal; ("sleep", s).
def session(steps):
    pid, fd = pty.fork()
    if pid == 0:
        env = dict(os.environ, TSIM_HISTORY=histfile, TERM="dumb")
        os.execve(tsim, [tsim], env)
    out = b""
    def drain(t):
        nonlocal out
        end = time.time() + t
        while time.time() < end:
            r, _, _ = select.select([fd], [], [], 0.02)
            if r:
                try:
                    d = os.read(fd, 4096)
                except OSError:
                    return
                if not d:
                    return
                out += d
    def wait_for(s, mark, t=5.0):
        end = time.time() + t
        while s.encode() not in out[mark:].replace(b"\r\n", b"\n") and time.time() < end:
            drain(0.02)
    mark = 0
    wait_for("> ", 0)
    for kind, x in steps:
        if kind == "w":
            mark = len(out)
            os.write(fd, x.encode())
        elif kind == "e":
            wait_for(x, mark)
        elif kind == "sig":
            os.kill(pid, x)
        elif kind == "sleep":
            drain(x)
    deadline = time.time() + 5
    while True:
        p, st = os.waitpid(pid, os.WNOHANG)
        if p:
            break
        if time.time() > deadline:
            os.kill(pid, signal.SIGKILL)
            p, st = os.waitpid(pid, 0)
            break
        drain(0.02)
    drain(0.1)
    code = os.WEXITSTATUS(st) if os.WIFEXITED(st) else 128 + os.WTERMSIG(st)
    return out.decode("utf-8", "replace").replace("\r\n", "\n"), code
w = lambda s: ("w", s)
e = lambda s: ("e", s)
out, code = session([w("1+2\n"), e("3\n> "),
                     w("for i = 1, 2 do\n"), e(">> "), w("print(i * 10)\n"), e(">> "),
                     w("end\n"), e("20\n> "),
                     w("half a line"), e("line"), w("\x03"), e("> "), w("=7\n"), e("7\n> "),
                     w("for i = 1, 2 do\n"), e(">> "), w("\x03"), e("> "), w("=70\n"), e("70\n> "),
                     w("while true do end\n"), e("end\n"), ("sleep", 0.3), ("sig", signal.SIGINT),
                     e("> "), w("=8\n"), e("8\n> "), w("tsim.vers\t\n"), e("\n> "), w("\x04")])
sys.stdout.write(out + "\n<status %d>\n" % code)
out, code = session([w("x = 1\n"), e("> "), ("sig", signal.SIGTERM)])
sys.stdout.write(out + "\n<status %d>\n" % code)
]==])
  local hist = TMP .. "/history"
  local out = sh("python3 " .. q(TMP .. "/pty_repl.py") .. " " .. q(TSIM) .. " " .. q(hist))
  local first, second = out:match("^(.-<status %d+>)(.*)$")
  first = first or out
  T.ok(first:find("tsim " .. version, 1, true) and first:find("> 1+2\n3\n", 1, true),
       "prompt (pty): banner, '> ' prompt, an expression prints its value", out)
  T.ok(first:find(">> print(i * 10)\n>> end\n10\n20\n", 1, true),
       "prompt (pty): a multi-line for loop with '>> ' continuation", out)
  T.ok(first:find("half a line^C\n> =7\n7\n", 1, true), "prompt (pty): Ctrl-C clears the line", out)
  T.ok(first:find("> for i = 1, 2 do\n>> ^C\n> =70\n70\n", 1, true),
       "prompt (pty): Ctrl-C abandons an unfinished statement", out)
  T.ok(first:find("stdin:1: interrupted", 1, true) and first:find("> =8\n8\n", 1, true),
       "prompt (pty): Ctrl-C interrupts a running command and returns to the prompt", out)
  T.ok(first:find("> tsim.version\n" .. version .. "\n", 1, true),
       "prompt (pty): Tab completes tsim.vers", out)
  T.ok(first:find("<status 0>", 1, true), "prompt (pty): Ctrl-D leaves with status 0", out)
  T.ok(second and second:find("<status 143>", 1, true), "prompt (pty): SIGTERM ends the session with 143", out)
  local h = readfile(hist) or ""
  T.ok(h:find("1+2\n", 1, true) and h:find("=8\n", 1, true) and not h:find("half a line", 1, true),
       "prompt (pty): history is saved to TSIM_HISTORY (cancelled lines are not)", h)
else
  print("ok - prompt (pty) # SKIP (required) python3 not found")
end

-- signals -------------------------------------------------------------------------
do
  -- start tsim in the background; once it has written the file $MARK (it runs),
  -- send the signal; report the exit status and the milliseconds it took.  A
  -- watchdog kills it after 20 s.
  local mark = TMP .. "/running"
  local function signal_run(args, sig)
    os.remove(mark)
    local cmd = "MARK=" .. q(mark) .. " " .. q(TSIM) .. " " .. args .. " & pid=$!; "
      .. "( sleep 20; kill -KILL $pid ) 2>/dev/null & wd=$!; "
      .. "i=0; while [ ! -f " .. q(mark) .. " ] && [ $i -lt 200 ]; do sleep 0.05; i=$((i+1)); done; "
      .. "sleep 0.1; t0=$(date +%s%N); kill -" .. sig .. " $pid; wait $pid; rc=$?; "
      .. "t1=$(date +%s%N); kill $wd 2>/dev/null; echo \"$rc $(( (t1 - t0) / 1000000 ))\""
    local out, err = sh(cmd)
    local rc, ms = out:match("(%d+) (%d+)")
    return tonumber(rc), tonumber(ms), err
  end
  local ready = "io.open(os.getenv('MARK'), 'w'):close() "
  local rc, ms, err = signal_run("-e " .. q(ready .. "while true do end"), "INT")
  T.ok(rc == 130, "SIGINT during a Lua loop: exit status 130", tostring(rc) .. " " .. err)
  T.ok(err:find("interrupted", 1, true), "SIGINT: the message says 'interrupted'", err)
  T.ok(ms and ms < 2000, "SIGINT: tsim stops promptly", tostring(ms) .. " ms")
  writefile(TMP .. "/cleanup.lua", ready .. "\n" .. [[
local closer <close> = setmetatable({}, {__close = function() io.stderr:write("closed\n") end})
held = setmetatable({}, {__gc = function() io.stderr:write("collected\n") end})
local n = 0
while true do n = n + 1 end
]])
  rc, ms, err = signal_run(q(TMP .. "/cleanup.lua"), "TERM")
  T.ok(rc == 143, "SIGTERM during a script: exit status 143", tostring(rc) .. " " .. err)
  T.ok(err:find("cleanup.lua:5: interrupted", 1, true), "SIGTERM: 'file:line: interrupted'", err)
  T.ok(err:find("closed", 1, true) and err:find("collected", 1, true),
       "SIGTERM: __close and __gc handlers run (files get closed)", err)
  rc, ms, err = signal_run(q(TMP .. "/cleanup.lua"), "INT")
  T.ok(rc == 130 and err:find("closed", 1, true), "SIGINT: __close runs, status 130", err)
  local out
  out, err = sh("trap '' TERM; MARK=" .. q(mark) .. " " .. q(TSIM) .. " -e " .. q(ready
    .. "local t = os.clock() while os.clock() < t + 1 do end print('survived')")
    .. " & pid=$!; i=0; while [ ! -f " .. q(mark) .. " ] && [ $i -lt 200 ]; do sleep 0.05; i=$((i+1)); done; "
    .. "kill -TERM $pid; wait $pid; echo \"rc=$?\"")
  T.ok(out == "survived\nrc=0\n", "a SIGTERM ignored by the parent (nohup-like) stays ignored", out .. err)
end

-- the Lua module from a stock lua5.4 ------------------------------------------------
do
  local so = TSIM:gsub("tsim$", "tsim.so")
  local keys = "local t = {} for k in pairs(tsim) do t[#t + 1] = k end table.sort(t) "
            .. "io.write(tsim.version, ' ', table.concat(t, ','))"
  if has("lua5.4") then
    local out, err, rc = sh("cd " .. q(TMP) .. " && " .. SAN_PRELOAD .. "lua5.4 -e " .. q("package.cpath = "
      .. string.format("%q", so:gsub("tsim%.so$", "?.so")) .. " .. ';' .. package.cpath; "
      .. "tsim = require 'tsim'; " .. keys))
    local mine = tsim("-e " .. q(keys))
    T.ok(rc == 0 and out:find("^" .. version:gsub("%p", "%%%0") .. " "), "require 'tsim' from lua5.4 "
         .. "with build/tsim.so", out .. err)
    T.ok(out == mine, "the module has the same fields as tsim's global", out .. " vs " .. mine)
  else
    T.ok(false, "require 'tsim' from lua5.4", "lua5.4 not installed (scripts/install-deps.sh)")
  end
end

-- embedding of lua/ --------------------------------------------------------------
do
  -- every lua/*.lua is in package.preload as tsim.<basename>
  local names = run("ls " .. q(ROOT .. "/lua") .. " 2>/dev/null")
  local missing = {}
  for base in names:gmatch("([%w_-]+)%.lua\n") do
    if type(package.preload["tsim." .. base]) ~= "function" then missing[#missing + 1] = base end
  end
  T.ok(#missing == 0, "every lua/*.lua is preloaded as tsim.<basename>", table.concat(missing, " "))

  -- byte-exact round trip through scripts/embed_lua.sh and a C compiler
  local bytes = {}
  for i = 0, 255 do bytes[#bytes + 1] = string.char(i) end
  local tricky = "-- \"quotes\" 'single' \\ backslash \\n ??= ??/ trigraphs\n"
              .. "local s = [==[ long ]] string ]==] -- µ = 10⁻⁶ ☃\r\n"
              .. table.concat(bytes) .. "\n\n\\\n\"" .. "\0" .. "007" .. "\1" .. "23 no final newline"
  local big = string.rep("x = 1 -- padding line ?\n", 3000)
  writefile(TMP .. "/tricky.lua", tricky)
  writefile(TMP .. "/empty.lua", "")
  writefile(TMP .. "/big-file.lua", big)
  writefile(TMP .. "/driver.c", [[
#include <stdio.h>
#include "lua/ltsim.h"
int main(int argc, char **argv)
{
    int n = 0;
    for (const struct tsim_embedded *e = tsim_embedded_files(); e->name != NULL; e++, n++) {
        char path[4096];
        snprintf(path, sizeof path, "%s/%s.out", argc > 1 ? argv[1] : ".", e->name);
        FILE *f = fopen(path, "wb");
        if (f == NULL || fwrite(e->source, 1, e->length, f) != e->length || e->source[e->length] != 0)
            return 1;
        fclose(f);
        printf("%s %s %zu\n", e->name, e->chunkname, e->length);
    }
    printf("count %d\n", n);
    return 0;
}
]])
  local cc = os.getenv("CC") or "cc"
  local function embed(files, tag)
    local c = TMP .. "/emb_" .. tag .. ".c"
    local _, err, rc = sh("sh " .. q(ROOT .. "/scripts/embed_lua.sh") .. " " .. files .. " > " .. q(c))
    if rc ~= 0 then return nil, "embed_lua.sh failed: " .. err end
    local exe = TMP .. "/drv_" .. tag
    _, err, rc = sh(cc .. " -std=c11 -Wall -Wextra -Werror -I" .. q(ROOT .. "/src") .. " -o " .. q(exe)
                    .. " " .. q(TMP .. "/driver.c") .. " " .. q(c))
    if rc ~= 0 then return nil, "compiling the generated file failed: " .. err end
    local out
    out, err, rc = sh(q(exe) .. " " .. q(TMP))
    if rc ~= 0 then return nil, "driver failed " .. err end
    return out
  end
  local out, why = embed(q(TMP .. "/tricky.lua") .. " " .. q(TMP .. "/empty.lua") .. " "
                         .. q(TMP .. "/big-file.lua"), "3")
  T.ok(out, "embed_lua.sh output compiles without warnings", why)
  out = out or ""
  T.ok(out:find("tsim.tricky @lua/tricky.lua " .. #tricky .. "\n", 1, true)
       and out:find("tsim.empty @lua/empty.lua 0\n", 1, true)
       and out:find("tsim.big-file @lua/big-file.lua " .. #big .. "\n", 1, true)
       and out:find("count 3\n", 1, true), "embedded names, chunk names, lengths", out)
  T.ok(readfile(TMP .. "/tsim.tricky.out") == tricky, "embedding is byte-exact (all 256 bytes, "
       .. "quotes, backslashes, trigraphs, long strings, µ, CRLF, NUL)")
  T.ok(readfile(TMP .. "/tsim.empty.out") == "", "an empty file embeds as an empty string")
  T.ok(readfile(TMP .. "/tsim.big-file.out") == big, "a large file embeds byte-exact")
  out, why = embed("", "0")
  T.ok(out == "count 0\n", "no files: an empty table", why or out)
  writefile(TMP .. "/bad name.lua", "")
  local _, err, rc = sh("sh " .. q(ROOT .. "/scripts/embed_lua.sh") .. " " .. q(TMP .. "/bad name.lua"))
  T.ok(rc ~= 0 and err:find("bad name.lua", 1, true), "embed_lua.sh refuses a name that is no module name", err)
end

-- the host API (src/lua/tsim_lua.h): a C host linked from this build's objects ------
do
  writefile(TMP .. "/host.c", [[
#include <signal.h>
#include <stdio.h>
#include <string.h>
#include <lauxlib.h>
#include "lua/tsim_lua.h"
static void mine(int sig) { (void)sig; }
int main(int argc, char **argv)
{
    (void)argc;
    struct sigaction sa, now;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = mine;
    sigaction(SIGINT, &sa, NULL);
    lua_State *L = luaL_newstate();
    if (tsim_lua_openlibs(L) != LUA_OK) return tsim_lua_report(L, 1), 2;
    int top = lua_gettop(L);
    int st = tsim_lua_dostring(L, "local t = tsim.tissue{ n = 30, seed = 4 }; t:relax(); "
                                  "io.write('contacts ', t:contacts(), '\\n')", "=scenario");
    printf("ok=%d top=%d\n", st == LUA_OK, lua_gettop(L) - top);
    st = tsim_lua_dostring(L, "\nlocal x = nil\nx.y = 1", "=scenario");
    const char *msg = lua_tostring(L, -1);
    printf("err=%d top=%d msg=%s\n", st == LUA_ERRRUN, lua_gettop(L) - top, msg);
    lua_pop(L, 1);
    char *args[] = {"one", "--task", "2", "--tasks", "3", "two"};
    st = tsim_lua_dofile(L, argv[1], 6, args);
    printf("file=%d top=%d\n", st == LUA_OK, lua_gettop(L) - top);
    char *bad[] = {"--task", "0"};
    st = tsim_lua_dofile(L, argv[1], 2, bad);
    printf("badslice=%d msg=%s\n", st, lua_tostring(L, -1));
    lua_pop(L, 1);
    st = tsim_lua_dostring(L, "tsim.proc.kill(tsim.proc.pid(), 'INT'); while true do end", "=loop");
    sigaction(SIGINT, NULL, &now);
    printf("interrupted=%d signal=%d handler_back=%d msg=%d\n", st == LUA_ERRRUN, tsim_lua_signal() == SIGINT,
           now.sa_handler == mine, strstr(lua_tostring(L, -1), "interrupted") != NULL);
    lua_pop(L, 1);
    tsim_lua_signal_clear();
    st = tsim_lua_dostring(L, "x = = 1", "=syntax");
    printf("syntax=%d sig=%d\n", st == LUA_ERRSYNTAX, tsim_lua_signal());
    tsim_lua_report(L, st);
    lua_close(L);
    return 0;
}
]])
  writefile(TMP .. "/scenario.lua", "print('args', table.concat({...}, ','), #arg, arg[0] ~= nil, tsim.slice.task, tsim.slice.tasks)\n")
  local objs = run("ls " .. q(B) .. "/obj/lua/*.o " .. q(B) .. "/obj/core/*.o " .. q(B) .. "/obj/analysis/*.o "
    .. q(B) .. "/obj/io/*.o 2>/dev/null"):gsub("\n", " ")
  local cc = os.getenv("CC") or "cc"
  local flags = run("pkg-config --cflags lua5.4 2>/dev/null"):gsub("\n", " ")
  local libs = run("pkg-config --libs lua5.4 gsl hdf5 2>/dev/null"):gsub("\n", " ")
  local _, err, rc = sh(cc .. SAN_FLAGS .. " -std=c11 -Wall -Wextra -Werror -D_POSIX_C_SOURCE=200809L -I" .. q(ROOT .. "/src")
    .. " " .. flags .. " -o " .. q(TMP .. "/host") .. " " .. q(TMP .. "/host.c") .. " " .. objs .. " " .. libs .. " -lm -lpthread")
  T.ok(rc == 0, "a C host compiles against src/lua/tsim_lua.h without warnings", err)
  local out
  out, err = sh(q(TMP .. "/host") .. " " .. q(TMP .. "/scenario.lua"))
  T.ok(out:find("contacts %d+\nok=1 top=0\n"), "host: tsim_lua_openlibs + dostring run a scenario, stack unchanged", out .. err)
  T.ok(out:find("err=1 top=1 msg=scenario:3: attempt to index a nil value (local 'x')\nstack traceback:", 1, true),
       "host: an error leaves the message with a traceback on the stack", out)
  T.ok(out:find("args\tone,two\t2\ttrue\t2\t3\nfile=1 top=0\n", 1, true),
       "host: dofile with arguments; the slice options are taken out into tsim.slice", out)
  T.ok(out:find("badslice=2 msg=--task needs a whole number >= 1, got '0'\n", 1, true), "host: a bad slice option", out)
  T.ok(out:find("interrupted=1 signal=1 handler_back=1 msg=1\n", 1, true),
       "host: SIGINT during a chunk interrupts it; the host's handler is put back", out)
  T.ok(out:find("syntax=1 sig=0\n", 1, true) and err:find("tsim: syntax:1: unexpected symbol near '='", 1, true),
       "host: a syntax error; tsim_lua_report prints it", out .. err)
end

-- luaopen_tsim with an embedded tsim.init: a tsim and a tsim.so linked from this
-- build's objects with a stand-in lua/ (init.lua, protocol.lua, a broken file)
do
  local objs = run("ls " .. q(B) .. "/obj/lua/*.o " .. q(B) .. "/obj/core/*.o " .. q(B) .. "/obj/analysis/*.o "
    .. q(B) .. "/obj/io/*.o 2>/dev/null | grep -v '/embedded\\.o$'")
  local app_objs = run("ls " .. q(B) .. "/obj/app/*.o"):gsub("\n", " ")
  objs = objs:gsub("\n", " ")
  local d = TMP .. "/fake"
  os.execute("mkdir -p " .. q(d .. "/lua"))
  writefile(d .. "/lua/init.lua", [[
local M = ...
M.from_init = "yes"
M.same = (require "tsim" == M)
M.protocol = require "tsim.protocol"
return M
]])
  writefile(d .. "/lua/protocol.lua", [[
local tsim = require "tsim"
return { v = tsim.version, args = table.concat({...}, ",") }
]])
  writefile(d .. "/lua/broken.lua", "local x = = 1\n")
  local cc = os.getenv("CC") or "cc"
  local libs = run("pkg-config --libs gsl hdf5 2>/dev/null"):gsub("\n", " ")
  local build = "sh " .. q(ROOT .. "/scripts/embed_lua.sh") .. " " .. q(d .. "/lua/init.lua") .. " "
    .. q(d .. "/lua/protocol.lua") .. " " .. q(d .. "/lua/broken.lua") .. " > " .. q(d .. "/emb.c")
    .. " && " .. cc .. " -fPIC -I" .. q(ROOT .. "/src") .. " -c " .. q(d .. "/emb.c") .. " -o " .. q(d .. "/emb.o")
    .. " && " .. cc .. SAN_FLAGS .. " -shared -o " .. q(d .. "/tsim.so") .. " " .. objs .. " " .. q(d .. "/emb.o") .. " " .. libs
    .. " -lm -lpthread && " .. cc .. SAN_FLAGS .. " -o " .. q(d .. "/tsim") .. " " .. app_objs .. " " .. objs .. " "
    .. q(d .. "/emb.o") .. " " .. run("pkg-config --libs lua5.4"):gsub("\n", " ") .. " " .. libs
    .. " -lreadline -lm -lpthread"
  local _, err, rc = sh(build)
  T.ok(rc == 0, "a tsim with a stand-in lua/ links", err)
  local probe = "print(tsim.from_init, tsim.same, tsim.protocol.v, tsim.protocol.args, "
    .. "package.loaded['tsim.init'] == tsim, package.loaded.tsim == tsim, "
    .. "require 'tsim.protocol' == tsim.protocol, select(2, pcall(require, 'tsim.broken')))"
  local want = "yes\ttrue\t" .. version .. "\ttsim.protocol,:preload:\ttrue\ttrue\ttrue\t"
    .. "lua/broken.lua:1: unexpected symbol near '='\n"
  local out
  out, err = sh(q(d .. "/tsim") .. " -e " .. q(probe))
  T.ok(out == want, "tsim.init gets the C table, may require 'tsim' and tsim.<file>; "
       .. "a broken file fails only at its require, naming lua/<file>:line", out .. err)
  if has("lua5.4") then
    out, err = sh("cd " .. q(d) .. " && " .. SAN_PRELOAD .. "lua5.4 -e " .. q("package.cpath = './?.so;' .. package.cpath; "
                  .. "tsim = require 'tsim'; " .. probe))
    T.ok(out == want, "... the same through require 'tsim' in lua5.4", out .. err)
  end
end

os.execute("rm -rf " .. q(TMP))
T.done()
