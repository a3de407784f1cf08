# splatrig batch example: one shard of `splatrig animate` per pod of a Kubernetes Indexed Job.
#
# AN EXAMPLE, NOT TESTED ON A REAL CLUSTER (the test suite only checks that this file parses and
# that its index arithmetic, `--frames $JOB_COMPLETION_INDEX/$SHARDS`, is what it runs elsewhere).
#
# Pod i (JOB_COMPLETION_INDEX, 0..completions-1) renders shard i of SHARDS: splatrig computes the
# range from the run's own frame count and writes the frames, under their numbers in the whole
# animation, into /data/frames/ on a volume every pod mounts (ReadWriteMany). Keep SHARDS equal to
# `completions`. When the Job is complete, k8s_merge_job.yaml encodes the frames into the file the
# single run writes, byte for byte:
#
#   kubectl apply -f k8s_indexed_job.yaml
#   kubectl wait --for=condition=complete job/splatrig-animate --timeout=6h
#   kubectl apply -f k8s_merge_job.yaml
#
# The image is yours to build (the splatrig CLI and its Debian packages; `./run build`).
apiVersion: batch/v1
kind: Job
metadata:
  name: splatrig-animate
spec:
  completionMode: Indexed
  completions: 8
  parallelism: 8
  backoffLimit: 8
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: shard
          image: registry.example.com/splatrig:0.1
          env:
            - name: SHARDS
              value: "8"  # = completions
          command: ["/bin/sh", "-c"]
          args:
            - >-
              exec splatrig animate /data/rig /data/motion.json -o /data/frames/ --fps 30
              --frames "$JOB_COMPLETION_INDEX/$SHARDS"
          resources:
            requests: {cpu: "4", memory: 4Gi}
          volumeMounts:
            - {name: data, mountPath: /data}
      volumes:
        - name: data
          persistentVolumeClaim: {claimName: splatrig-data}
