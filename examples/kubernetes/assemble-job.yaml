# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# Joins the 4 tiles of tiles-job.yaml into /work/image.exr with the merged stats beside it.
# Kubernetes Jobs have no dependencies of their own: run.sh applies this one once sphocc-tiles
# is complete. assemble refuses missing, overlapping and mixed tiles and then writes nothing.
apiVersion: batch/v1
kind: Job
metadata:
  name: sphocc-assemble
spec:
  backoffLimit: 2
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: assemble
          image: sphocc:latest
          command: ["sh", "-c"]
          args:
            - >-
              sphocc assemble /work/tiles/tile_0.exr /work/tiles/tile_1.exr
              /work/tiles/tile_2.exr /work/tiles/tile_3.exr -o /work/image.exr
              --tile-stats /work/tiles/tile_0.json,/work/tiles/tile_1.json,/work/tiles/tile_2.json,/work/tiles/tile_3.json
              --stats /work/image.stats.json
          volumeMounts:
            - name: work
              mountPath: /work
      volumes:
        - name: work
          persistentVolumeClaim:
            claimName: sphocc-work
