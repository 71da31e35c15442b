# The whole NVIDIA run of the project, stage by stage, into $1 (default /tmp/gpu): validation
# of the showcase (scene size and 1024x1024) and of the frame on GL, GL ES and OpenCL, Vulkan
# on its own (it needs the carried glslang-tools and vulkan wheels), the host's frame times,
# then `shadergen bench` at 1920x1080 and 3840x2160 (docs/bench.md, "Measured (GPU)").
# Run it from the repository root after `. benchmarks/nvidia/env.sh`; every stage writes its
# own log, so a run cut short still leaves what it finished. Stages may be named as arguments
# after the folder (default: all, in this order).
R=${1:-/tmp/gpu}; shift; REPO=$PWD
mkdir -p "$R"
E=$REPO/examples
T="--target glsl --target glsl_es --target opencl"
B="$T --target vulkan"   # bench times vulkan too
stage() { name=$1; shift; echo "== $name $(date -u +%T)" >>"$R/progress.txt"
  ( cd /tmp && "$@" ) >"$R/$name.out" 2>"$R/$name.err"; echo "rc=$? $(date -u +%T)" >>"$R/progress.txt"; }
all="info showcase frame vulkan host bench1080 showcase1024 bench2160"
for s in ${@:-$all}; do case $s in
  info) stage info sh -c 'nvidia-smi; python3 -c "import moderngl as m; c=m.create_context(standalone=True, backend=\"egl\"); print(c.info[\"GL_RENDERER\"], c.info[\"GL_VERSION\"])"; python3 -c "import pyopencl as cl; [print(p.name, p.version, d.name, d.driver_version) for p in cl.get_platforms() for d in p.get_devices()]"' ;;
  showcase) stage showcase shadergen validate $E/showcase.sg $T --require-backends --markdown --report "$R/showcase" ;;
  showcase1024) stage showcase1024 shadergen validate $E/showcase.sg $T --require-backends --markdown --size 1024x1024 -j 8 ;;
  frame) stage frame shadergen validate $E/frame.sg --frame $T --require-backends --markdown ;;
  vulkan) stage vulkan shadergen validate $E/showcase.sg --target vulkan --require-backends --markdown ;;
  host) stage host sh -c "shadergen build $E/frame.sg -o /tmp/framepack && for t in glsl glsl_es opencl; do python3 $E/host/render.py /tmp/framepack --target \$t --size 1920x1080 --repeat 5 --passes --out $R/frame1080-\$t.png; done" ;;
  bench1080) stage bench1080 sh -c "cp $REPO/docs/bench.md $R/bench.md && shadergen bench --size 1920x1080 --repeat 9 $B --markdown $R/bench.md --write-costs gpu --json > $R/bench1080.json && cp /tmp/site/shadergen/costs/gpu.json $R/gpu.json" ;;
  bench2160) stage bench2160 sh -c "shadergen bench --size 3840x2160 --repeat 5 $B --json > $R/bench2160.json" ;;
esac; done
echo "== done $(date -u +%T)" >>"$R/progress.txt"
