#!/bin/bash
# bifur against AUTO-07p, whole processes, alternating runs, on the same model.
#
#   bash benches/vs_auto07p.sh [RUNS]      (default 11 runs of each)
#
# AUTO-07p (Debian's auto-07p 0.9.2) runs the independent Fortran model of
# crosscheck/auto07p: the trivial solution to its Hopf point, then the periodic branch
# from the Hopf point to its first fold (LP), orthogonal collocation with NTST = 100,
# NCOL = 4, as two runs of the compiled equation executable (no Python front end, no
# compilation in the timing). bifur runs `bifur critical`: v_L, the whole periodic
# branch from the Hopf point to 1.5 v_L past every fold, and v_NL (more work than AUTO's
# run, which stops at the first fold). Prints the median wall and CPU times and the ratios.
# Installs auto-07p and gfortran with apt-get when they are missing and it can.
set -eu
RUNS=${1:-11}
ROOT=$(cd "$(dirname "$0")/.." && pwd)
if ! command -v gfortran >/dev/null 2>&1 || [ ! -d /usr/lib/auto-07p/lib ]; then
    if [ "$(id -u)" = 0 ]; then
        apt-get install -y auto-07p gfortran >/dev/null
    elif command -v sudo >/dev/null 2>&1; then
        sudo apt-get install -y auto-07p gfortran >/dev/null
    else
        echo "vs_auto07p: needs auto-07p and gfortran (apt-get install auto-07p gfortran)" >&2
        exit 2
    fi
fi
(cd "$ROOT" && cargo build --release --quiet)
BIFUR="$ROOT/target/release/bifur"
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
cd "$WORK"
cp "$ROOT/crosscheck/auto07p/bogie.f90" .
# The model at -O2 for any CPU of the architecture, as bifur and Debian's AUTO library are.
gfortran -O2 -fopenmp -std=legacy -c bogie.f90 -o bogie.o
gfortran -O2 -fopenmp bogie.o /usr/lib/auto-07p/lib/*.o -o bogie.exe
sed 's/NTST = 200/NTST = 100/' "$ROOT/crosscheck/auto07p/c.bogie" > c.eq
cat > c.po <<'CEOF'
NDIM = 4, IPS = 2, IRS = 2, ILP = 1
ICP = [1, 11]
NTST = 100, NCOL = 4, IAD = 3, ISP = 2, ISW = 1, IPLT = 0, NBC = 0, NINT = 0
NMX = 600, NPR = 1000, MXBF = 0, IID = 2, ITMX = 12, ITNW = 12, NWTN = 3, JAC = 0
EPSL = 1e-10, EPSU = 1e-10, EPSS = 1e-8
DS = -0.01, DSMIN = 1e-8, DSMAX = 0.2, IADS = 1
THL = {11: 0.0}
UZSTOP = {1: [50.0, 80.0]}
STOP = ['LP1']
CEOF
auto_once() {
    cp c.eq fort.2 && ./bogie.exe >eq.log 2>&1 && cp fort.8 s.eq
    cp c.po fort.2 && cp s.eq fort.3 && ./bogie.exe >po.log 2>&1
}
# One run of each first, to check both find the same fold.
auto_once
grep -q " LP " po.log || { echo "vs_auto07p: AUTO found no fold" >&2; exit 1; }
AUTO_LP=$(awk '$3 == "LP" {print $5; exit}' po.log)
BIFUR_VNL=$("$BIFUR" critical --json | tr -d ' \n' | sed -n 's/.*"v_nonlinear":\([0-9.eE+-]*\).*/\1/p')
# The same scope as AUTO's run, for a like-for-like ratio: the branch from the Hopf point
# down to the fold and back up to v_L + 0.2 m/s only (AUTO stops at the fold itself;
# bifur has no such stop, as the lowest fold need not be the first).
BIFUR_VL=$("$BIFUR" critical --json | tr -d ' \n' | sed -n 's/.*"v_linear":\([0-9.eE+-]*\).*/\1/p')
NEAR="5,$(awk -v v="$BIFUR_VL" 'BEGIN { printf "%.4f", v + 0.2 }')"

# Wall time by bash's EPOCHREALTIME, read without starting a process; CPU time (all
# threads, user and system) by `perf stat -e task-clock` in separate runs, where perf
# works (its own start is not counted).
export LC_ALL=C
: > times.txt
i=0
while [ "$i" -lt "$RUNS" ]; do
    t0=${EPOCHREALTIME:-$(date +%s.%N)}; auto_once; t1=${EPOCHREALTIME:-$(date +%s.%N)}
    "$BIFUR" critical >/dev/null 2>&1; t2=${EPOCHREALTIME:-$(date +%s.%N)}
    OMP_NUM_THREADS=1 auto_once; t3=${EPOCHREALTIME:-$(date +%s.%N)}
    "$BIFUR" critical --v-range "$NEAR" >/dev/null 2>&1; t4=${EPOCHREALTIME:-$(date +%s.%N)}
    echo "$t0 $t1 $t2 $t3 $t4" >> times.txt
    i=$((i + 1))
done
cpu() { # task-clock [ms] of one run of the command
    perf stat -x, -e task-clock -o cpu.txt "$@" >/dev/null 2>&1 && awk -F, '/task-clock/ {print $1}' cpu.txt
}
: > cpu_times.txt
if perf stat -e task-clock true >/dev/null 2>&1; then
    i=0
    while [ "$i" -lt "$RUNS" ]; do
        a=$(cpu bash -c 'cp c.eq fort.2 && ./bogie.exe && cp fort.8 s.eq && cp c.po fort.2 && cp s.eq fort.3 && ./bogie.exe')
        b=$(cpu "$BIFUR" critical)
        echo "$a $b" >> cpu_times.txt
        i=$((i + 1))
    done
fi
awk -v runs="$RUNS" -v lp="$AUTO_LP" -v vnl="$BIFUR_VNL" -v near="$NEAR" '
    FILENAME == "times.txt" { n++; a[n] = $2 - $1; b[n] = $3 - $2; c[n] = $4 - $3; d[n] = $5 - $4; next }
    { m++; ca[m] = $1; cb[m] = $2 }
    function median(x, n,   i, j, t) {
        for (i = 1; i <= n; i++) for (j = i + 1; j <= n; j++) if (x[j] < x[i]) { t = x[i]; x[i] = x[j]; x[j] = t }
        return (n % 2) ? x[(n + 1) / 2] : (x[n / 2] + x[n / 2 + 1]) / 2
    }
    END {
        ma = median(a, n); mb = median(b, n); mc = median(c, n); md = median(d, n)
        printf "| run | median wall time [s] | AUTO / run |\n|---|---|---|\n"
        printf "| AUTO-07p, Hopf point to first fold, NTST 100, OpenMP on both cores (fold at %s m/s) | %.4f | 1 |\n", lp, ma
        printf "| AUTO-07p, the same on one core (OMP_NUM_THREADS=1) | %.4f | %.2f |\n", mc, ma / mc
        printf "| bifur critical: v_L, the whole branch to 1.5 v_L, v_NL = %.10f m/s | %.4f | %.2f |\n", vnl, mb, ma / mb
        printf "| bifur critical --v-range %s: the scope of the AUTO-07p run | %.4f | %.2f |\n", near, md, ma / md
        if (m > 0) {
            mca = median(ca, m); mcb = median(cb, m)
            printf "\n| CPU time (all threads) | median [ms] | AUTO / run |\n|---|---|---|\n"
            printf "| AUTO-07p, both cores | %.1f | 1 |\n| bifur critical | %.1f | %.2f |\n", mca, mcb, mca / mcb
        }
        printf "\n%d alternating runs of each.\n", n
    }' times.txt cpu_times.txt
