# A Monte Carlo campaign as a Kubernetes Indexed Job: pod I of COMPLETIONS runs
# `host-sim montecarlo --shard I/COMPLETIONS` into /results/shard-I on a shared volume; the
# merge Job below joins them once every index has succeeded (kubectl wait, then apply it).
#
#   kubectl apply -f deploy/k8s/montecarlo-job.yaml        # creates the PVC and the Indexed Job
#   kubectl wait --for=condition=complete job/auv-montecarlo --timeout=24h
#   kubectl apply -f deploy/k8s/montecarlo-merge-job.yaml
#
# The image is any image with the host-sim binary on PATH (e.g. built from this repository
# with `cargo build --release -p host-sim` and copied into a debian:bookworm-slim image);
# set `image:` to yours. RUNS, SEED and the shard count (completions and the --shard
# denominator) must be the same in both manifests.
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: auv-montecarlo-results
spec:
  accessModes: [ReadWriteMany]
  resources:
    requests:
      storage: 1Gi
---
apiVersion: batch/v1
kind: Job
metadata:
  name: auv-montecarlo
spec:
  completionMode: Indexed
  completions: 50
  parallelism: 50
  backoffLimitPerIndex: 2
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: shard
          image: registry.example/auv/host-sim:latest
          command: ["/bin/sh", "-c"]
          args:
            - >-
              exec host-sim montecarlo --runs "$RUNS" --seed "$SEED"
              --shard "$JOB_COMPLETION_INDEX/50" --out "/results/shard-$JOB_COMPLETION_INDEX"
          env:
            - name: RUNS
              value: "100000"
            - name: SEED
              value: "1"
            - name: RAYON_NUM_THREADS
              value: "2"
          resources:
            requests:
              cpu: "2"
              memory: 512Mi
          volumeMounts:
            - name: results
              mountPath: /results
      volumes:
        - name: results
          persistentVolumeClaim:
            claimName: auv-montecarlo-results
