# A split build on Kubernetes (docs/design.md, "Split builds"): an Indexed Job whose pod K - 1
# builds part K of N (`spherelet build --part K/N`), and a Job that waits for the N part files and
# merges them into the forest (`spherelet merge`), byte for byte the single build's. Both share
# one ReadWriteMany volume holding the raster (/data) and the parts and forest (/work).
#
#   kubectl apply -f docker/k8s/split-build.yaml
#   kubectl wait --for=condition=complete job/spherelet-merge --timeout=24h
#
# N is 4 here: to change it, change `completions`, `parallelism` and the two N in the commands.
# Memory: a part reads the whole raster and builds the whole base, so each needs about the single
# build's peak (docs/benchmarks.md, "Split builds": 2.9 GB for ETOPO5 at level 10, 50 m).
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: spherelet-build
spec:
  accessModes: [ReadWriteMany]
  resources:
    requests:
      storage: 20Gi
---
apiVersion: batch/v1
kind: Job
metadata:
  name: spherelet-parts
spec:
  completionMode: Indexed
  completions: 4
  parallelism: 4
  backoffLimitPerIndex: 2  # a failed part is retried alone (Kubernetes 1.29+)
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: part
          image: spherelet:latest
          command: ["sh", "-c"]
          args:
            - >-
              spherelet build --input /data/raster.tif --level 10 --tolerance 50
              --output /work/forest.forest --part $((JOB_COMPLETION_INDEX + 1))/4
          resources:
            requests: {cpu: "2", memory: 3Gi}
            limits: {memory: 4Gi}
          volumeMounts:
            - {name: build, mountPath: /data, subPath: data, readOnly: true}
            - {name: build, mountPath: /work, subPath: work}
      volumes:
        - name: build
          persistentVolumeClaim: {claimName: spherelet-build}
---
apiVersion: batch/v1
kind: Job
metadata:
  name: spherelet-merge
spec:
  backoffLimit: 2
  activeDeadlineSeconds: 86400  # a part that never comes ends the wait
  template:
    spec:
      restartPolicy: Never
      initContainers:
        # A part file appears only whole (written to a temporary and renamed).
        - name: wait-for-parts
          image: spherelet:latest
          command: ["sh", "-c"]
          args:
            - >-
              until [ "$(ls /work/forest.forest.part-*-of-4 2>/dev/null | wc -l)" -eq 4 ];
              do sleep 10; done
          volumeMounts:
            - {name: build, mountPath: /work, subPath: work}
      containers:
        - name: merge
          image: spherelet:latest
          command: ["sh", "-c"]
          args:
            # The parts go once merged, so that a later run's wait counts its own alone.
            - >-
              spherelet merge /work/forest.forest.part-*-of-4 --output /work/forest.forest
              && rm -f /work/forest.forest.part-*-of-4
          resources:
            requests: {cpu: "2", memory: 3Gi}
            limits: {memory: 4Gi}
          volumeMounts:
            - {name: build, mountPath: /data, subPath: data, readOnly: true}
            - {name: build, mountPath: /work, subPath: work}
      volumes:
        - name: build
          persistentVolumeClaim: {claimName: spherelet-build}
