# The merge of validate.yaml's shards into /sweep/merged; apply it once
# monodrive-validate is complete. Refuses (exit 1, naming the shard) missing,
# repeated, interrupted or foreign shards.
apiVersion: batch/v1
kind: Job
metadata:
  name: monodrive-merge
spec:
  backoffLimit: 0
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: monodrive:latest
          command: ["/bin/sh", "-c"]
          args: ["monodrive merge /sweep/shard-* --out /sweep/merged"]
          volumeMounts:
            - { name: sweep, mountPath: /sweep }
      volumes:
        - name: sweep
          persistentVolumeClaim: { claimName: monodrive-sweep }
