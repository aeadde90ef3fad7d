#!/bin/bash
# One `bifur serve` instance as a job of UM-Bridge's load balancer on Slurm: copy this
# file over umbridge/hpc/slurm_scripts/job.sh (https://github.com/UM-Bridge/umbridge,
# hpc/README.md), build the balancer there (`make`), then on the login node:
#
#   ./load-balancer --scheduler=slurm          # serves at http://localhost:4242
#
# and point any UM-Bridge client at it: umbridge.HTTPModel("http://localhost:4242",
# "critical_speeds"). The balancer submits this job for each request it has no idle
# server for, forwards the requests to the servers and so runs them concurrently.
# Each server answers with `bifur critical`'s numbers, cold, whatever the order.
#
# For short evaluations (a v_L and v_NL take about 10 ms) Slurm's submission time
# dominates: use the balancer's HyperQueue scheduler (hpc/hq_scripts/job.sh takes the
# same body), or batch the samples and call bifur.critical_many in a job (docs/python.md).
#SBATCH --job-name=bifur-serve
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
#SBATCH --time=01:00:00
set -euo pipefail

# A free port on this node (the balancer's is_port_free helper, as its own job.sh does).
port=$(shuf -i 1024-65535 -n 1)
until ./is_port_free "$port"; do port=$(shuf -i 1024-65535 -n 1); done
export PORT=$port

# CHANGE ME: the path of bifur, the model's inputs and fixed parameters.
bifur serve --host 0.0.0.0 --port "$PORT" --uncertain k6,k4,D2 \
  --threads "${SLURM_CPUS_PER_TASK:-1}" &

host=$(hostname -I | awk '{print $1}')
until curl -s "http://$host:$port/Info" > /dev/null; do sleep 1; done

# Tell the balancer where this server is, then keep the job alive.
mkdir -p "$UMBRIDGE_LOADBALANCER_COMM_FILEDIR"
echo "http://$host:$port" > "$UMBRIDGE_LOADBALANCER_COMM_FILEDIR/url-$SLURM_JOB_ID.txt"
sleep infinity
