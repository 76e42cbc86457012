#!/usr/bin/env bash
# Our core against LAMMPS on the same bed, one core each, in one run: the ratio is the figure to
# quote (the host's speed drifts by +-30% within minutes; a ratio of interleaved runs does not).
#
# The bed: bench_step's saturated 500-grain state (2 s of transport at theta = 0.1, drag and
# feedback), kept in its own cache folder. Both codes then run STEPS steps of it with contacts,
# walls and gravity only (no wind: the airborne grains fall back onto the bed):
#  - ours: bench_step's grains:500/all_effects:0 case with wind.enabled=false (CPU time of the
#    timed steps, after its 0.01 s of warm-up);
#  - LAMMPS (Debian's lammps package, lmp): atom_style sphere in 2d, pair gran/hooke with our
#    stiffness and normal damping and no tangential force, fix wall/gran hooke for the two walls,
#    the floor grains frozen, the same dt and skin; the CPU time of its loop (loop time x CPU use).
# The rate of each is mobile grains x steps / CPU seconds; rounds alternate, each code keeps the
# best of ROUNDS. Our law is per unit mass (a_i = -(k xi + gamma v_n) n); LAMMPS's is a force with
# the reduced mass, so Kn = k m(D_mean) and gamma_n = 2 gamma (the same law for equal masses).
# The walls take meff = m there, so their gamma_n is ours; a contact with a frozen floor grain
# (meff = m too) keeps the pair's 2 gamma, twice our damping of it (the work per contact is the
# same).
#
# Usage: bench/lammps_ratio.sh [BUILD_DIR] [STEPS] [ROUNDS]     (not run in CI)
set -euo pipefail
cd "$(dirname "$0")/.."
build="${1:-build}"
steps="${2:-60000}"
rounds="${3:-2}"
skin=0.3  # D_mean, run.skin for both codes
command -v lmp > /dev/null || { echo "lammps_ratio: lmp not found (apt-get install lammps)" >&2; exit 1; }

export SALTATION_BENCH_CACHE="${SALTATION_LAMMPS_CACHE:-/tmp/saltation-lammps-ratio}"
mkdir -p "$SALTATION_BENCH_CACHE"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

ours() {  # prints our particle-steps/s
  SALTATION_BENCH_STEPS="$steps" SALTATION_BENCH_SET="wind.enabled=false run.skin=$skin" \
    "$build/bench_step" \
    --benchmark_filter='grains:500/all_effects:0/' --benchmark_repetitions=1 \
    --benchmark_format=json 2> /dev/null |
    python3 -c "import json,sys; print(json.load(sys.stdin)['benchmarks'][0]['particle_steps_per_s'])"
}

ours > /dev/null  # simulates and keeps the saturated state on the first run (a minute or so)
state=$(ls "$SALTATION_BENCH_CACHE"/state-*.txt | head -n 1)

# The model's constants from a grain-free run of the same scene (summary.json's parameters).
"$build/saltation" run assets/scenes/onset.toml -q --no-render --no-bed-cache --out "$tmp/model" \
  --set grains.count=0 --set trigger.count=0 --set run.duration=1e-4 --set wind.enabled=false \
  2> /dev/null
python3 - "$tmp/model/summary.json" "$state" "$tmp" "$skin" "$steps" << 'EOF'
import json, math, sys
p = json.load(open(sys.argv[1]))["parameters"]
state, tmp, skin, steps = sys.argv[2], sys.argv[3], float(sys.argv[4]), int(sys.argv[5])
D, rho = p["d_mean"], 2650.0  # grains.density
m = rho * math.pi * D**3 / 6  # LAMMPS's 2d spheres keep the mass 4/3 pi r^3 rho, as ours
grains = [line.split() for line in open(state)]
with open(f"{tmp}/bed.data", "w") as f:
    f.write(f"saturated bed from {state}\n\n{len(grains)} atoms\n2 atom types\n\n")
    f.write(f"0 {p['width']!r} xlo xhi\n{-2 * D!r} {p['height'] + 2 * D!r} ylo yhi\n")
    f.write(f"{-D!r} {D!r} zlo zhi\n\nAtoms # sphere\n\n")
    for n, (x, y, vx, vy, d, fixed) in enumerate(grains, 1):
        f.write(f"{n} {1 if fixed == '1' else 2} {d} {rho} {x} {y} 0\n")
    f.write("\nVelocities\n\n")
    for n, (x, y, vx, vy, d, fixed) in enumerate(grains, 1):
        f.write(f"{n} {vx} {vy} 0 0 0 0\n")
kn, gn = p["k"] * m, 2 * p["gamma"]
with open(f"{tmp}/in.bed", "w") as f:
    f.write(f"""units si
dimension 2
atom_style sphere
boundary p f p
newton off
comm_modify vel yes
read_data {tmp}/bed.data
group floor type 1
group mobile type 2
neighbor {skin * D!r} bin
neigh_modify delay 0 every 1 check yes exclude type 1 1
pair_style gran/hooke {kn!r} 0.0 {gn!r} 0.0 0.0 0
pair_coeff * *
fix frozen floor freeze
fix move mobile nve/sphere
fix gravity mobile gravity 9.81 vector 0 -1 0
fix bottom mobile wall/gran hooke {kn!r} 0.0 {p['gamma_wall']!r} 0.0 0.0 0 yplane 0.0 NULL
fix top mobile wall/gran hooke {kn!r} 0.0 {p['gamma_top']!r} 0.0 0.0 0 yplane NULL {p['height']!r}
fix flat all enforce2d
timestep {p['dt']!r}
thermo {steps}
run {steps}
""")
print(sum(1 for g in grains if g[5] != "1"), file=open(f"{tmp}/mobile", "w"))
EOF
mobile=$(cat "$tmp/mobile")

theirs() {  # prints LAMMPS's particle-steps/s over the CPU time of its loop
  lmp -in "$tmp/in.bed" -log none -nocite -screen "$tmp/lmp.out" > /dev/null
  python3 - "$tmp/lmp.out" "$mobile" << 'EOF'
import re, sys
out = open(sys.argv[1]).read()
loop, steps = re.search(r"Loop time of (\S+) on 1 procs for (\d+) steps", out).groups()
cpu = float(re.search(r"([\d.]+)% CPU use", out).group(1)) / 100
print(int(sys.argv[2]) * int(steps) / (float(loop) * cpu))
EOF
}

best_ours=0 best_theirs=0
for r in $(seq "$rounds"); do
  a=$(ours)
  b=$(theirs)
  printf 'round %d: ours %.3g, LAMMPS %.3g particle-steps/s\n' "$r" "$a" "$b"
  best_ours=$(python3 -c "print(max($best_ours, $a))")
  best_theirs=$(python3 -c "print(max($best_theirs, $b))")
done
python3 -c "print('best of $rounds: ours %.3g, LAMMPS %.3g particle-steps/s: ours / LAMMPS = %.2f' % ($best_ours, $best_theirs, $best_ours / $best_theirs))"
