# Joins the shards of deploy/k8s/montecarlo-job.yaml into /results/merged/montecarlo.json
# (equal, run for run, to one process running the whole campaign). Apply after the Indexed
# Job has completed; see that file.
apiVersion: batch/v1
kind: Job
metadata:
  name: auv-montecarlo-merge
spec:
  backoffLimit: 1
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: registry.example/auv/host-sim:latest
          command: ["/bin/sh", "-c"]
          args:
            - exec host-sim montecarlo merge /results/shard-* --out /results/merged
          volumeMounts:
            - name: results
              mountPath: /results
      volumes:
        - name: results
          persistentVolumeClaim:
            claimName: auv-montecarlo-results
