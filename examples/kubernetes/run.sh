#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# Runs tiles-job.yaml, waits for all its pods to succeed, then runs assemble-job.yaml
# (docs/distributed.md). The claim sphocc-work must hold scene.json (and its meshes) and a
# tiles/ folder. TIMEOUT (default 1h) bounds each wait.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
timeout=${TIMEOUT:-1h}
kubectl apply -f "$here/tiles-job.yaml"
kubectl wait --for=condition=complete --timeout="$timeout" job/sphocc-tiles
kubectl apply -f "$here/assemble-job.yaml"
kubectl wait --for=condition=complete --timeout="$timeout" job/sphocc-assemble
