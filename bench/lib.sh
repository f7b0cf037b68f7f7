# What the callgrind scripts of bench/ share. Source it from the repository's root.

# bench_binary CRATE BENCH: builds `cargo bench -p CRATE --bench BENCH` (release) and
# prints the path of its executable.
bench_binary() {
  cargo bench -p "$1" --bench "$2" --locked --no-run --message-format=json 2>/dev/null |
    python3 -c 'import json, sys
for l in sys.stdin:
    m = json.loads(l)
    if m.get("reason") == "compiler-artifact" and m["target"]["name"] == sys.argv[1] and m.get("executable"):
        print(m["executable"])' "$2"
}

# need_valgrind SCRIPT: exits with a one-line error if valgrind is missing.
need_valgrind() {
  command -v valgrind >/dev/null || { echo "$1: valgrind is not installed" >&2; exit 1; }
}
