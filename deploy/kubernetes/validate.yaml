# A sharded monodrive validation as a Kubernetes Indexed Job: pod K runs
# `validate --shard K/N` (K = JOB_COMPLETION_INDEX, N = completions) into
# /sweep/shard-K on a shared volume; the merge Job then runs once every index
# succeeded. Documented, not tested here (the Slurm path is: .ci/slurm).
#
#   kubectl apply -f validate.yaml            # the shards
#   kubectl wait --for=condition=complete job/monodrive-validate --timeout=24h
#   kubectl apply -f merge.yaml               # the merged report in /sweep/merged
#
# The image must hold the monodrive binary (e.g. built with `cargo install
# --path .` in a Dockerfile); the PersistentVolumeClaim `monodrive-sweep` must
# be ReadWriteMany so that every pod writes its shard beside the others.
apiVersion: batch/v1
kind: Job
metadata:
  name: monodrive-validate
spec:
  completionMode: Indexed
  completions: 8          # N, the shard count
  parallelism: 8
  backoffLimitPerIndex: 2 # a failed shard is retried on its own
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: shard
          image: monodrive:latest
          env:
            - name: SHARDS
              value: "8"  # keep equal to completions
          command: ["/bin/sh", "-c"]
          # 3 (a verdict not as expected) and 4 (a metric moved) are results the
          # merge reports, not failures of the shard.
          args:
            - >-
              monodrive validate --quiet --jobs 1
              --shard "$JOB_COMPLETION_INDEX/$SHARDS"
              --out "/sweep/shard-$JOB_COMPLETION_INDEX";
              s=$?; [ $s -eq 3 ] || [ $s -eq 4 ] && exit 0; exit $s
          resources:
            requests: { cpu: "1", memory: 1Gi }
          volumeMounts:
            - { name: sweep, mountPath: /sweep }
      volumes:
        - name: sweep
          persistentVolumeClaim: { claimName: monodrive-sweep }
