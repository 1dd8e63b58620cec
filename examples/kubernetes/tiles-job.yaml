# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# One render as 4 tiles: an Indexed Job whose pod K renders `--tile K/4` (docs/distributed.md).
# Kubernetes sets JOB_COMPLETION_INDEX in each pod of an Indexed Job. The scene and the tiles
# live on a shared volume (the claim sphocc-work, ReadWriteMany); the image is any image with
# the sphocc executable on its PATH (built from this repository). run.sh applies this Job, waits
# for it and then applies assemble-job.yaml.
apiVersion: batch/v1
kind: Job
metadata:
  name: sphocc-tiles
spec:
  completionMode: Indexed
  completions: 4       # the N of --tile K/N: keep the two equal
  parallelism: 4
  backoffLimit: 8
  template:
    spec:
      restartPolicy: OnFailure
      containers:
        - name: render
          image: sphocc:latest
          command: ["sh", "-c"]
          args:
            - >-
              sphocc render /work/scene.json --tile "$JOB_COMPLETION_INDEX/4"
              -o "/work/tiles/tile_$JOB_COMPLETION_INDEX.exr"
              --stats "/work/tiles/tile_$JOB_COMPLETION_INDEX.json"
          resources:
            requests:
              cpu: "4"
          volumeMounts:
            - name: work
              mountPath: /work
      volumes:
        - name: work
          persistentVolumeClaim:
            claimName: sphocc-work
