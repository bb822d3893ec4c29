#!/bin/sh
# Installs driftflow into a scratch prefix, builds examples/gain_plugin
# against the installed CMake package, and runs it through the installed CLI.
set -eu
src="$1"; build="$2"; work="$3"
rm -rf "$work"; mkdir -p "$work"
cmake --install "$build" --prefix "$work/prefix" >/dev/null
cmake -S "$src/examples/gain_plugin" -B "$work/gain" -G Ninja \
  -DCMAKE_PREFIX_PATH="$work/prefix" >/dev/null
cmake --build "$work/gain" >/dev/null
cli="$work/prefix/bin/driftflow"
"$cli" plugins gain --plugin-path "$work/gain/plugins" | grep -q "Multiplies every sample"
"$cli" plugins | grep -q "file_source"   # installed plugins found beside the library
printf '1\n2\n-3.5\n' > "$work/in.csv"
cat > "$work/g.pbtxt" <<GRAPH
name: "gain"
node { name: "src" plugin: "file_source" output_stream: "a" param { key: "path" value: "$work/in.csv" } }
node { name: "x2" plugin: "gain" input_stream: "a" output_stream: "b" param { key: "factor" value: "2" } }
node { name: "out" plugin: "csv_sink" input_stream: "b" param { key: "report_file" value: "b.csv" } }
GRAPH
"$cli" run "$work/g.pbtxt" --plugin-path "$work/gain/plugins" --out "$work/out" 2>/dev/null
test "$(cut -d, -f3 "$work/out/b.csv" | tr '\n' ' ')" = "value 2 4 -7 "
echo "out-of-tree plugin ok"
# The Python package where `cmake --install` put it (when it was built):
# importable from there, its plugins found beside the installed library.
for package in "$work"/prefix/lib/python3*/dist-packages; do
  [ -d "$package/driftflow" ] || continue
  PYTHONPATH="$package" /usr/bin/python3 -c "
import driftflow
assert 'file_source' in [p.name for p in driftflow.plugins()]
g = driftflow.Graph.load('$work/g.pbtxt')
g.run(out='$work/py_out', plugin_path=['$work/gain/plugins'], quiet=True)
"
  test "$(cut -d, -f3 "$work/py_out/b.csv" | tr '\n' ' ')" = "value 2 4 -7 "
  echo "installed python package ok"
done
