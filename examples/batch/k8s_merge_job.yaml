# splatrig batch example: the merge after k8s_indexed_job.yaml is complete (see there). AN
# EXAMPLE, NOT TESTED ON A REAL CLUSTER. `encode` reads /data/frames/frame_00000.png, ... (a gap,
# a shard that did not run, is an error naming the missing frame) and writes /data/anim.mp4, the
# single run's file byte for byte; give it the animate shards' --fps.
apiVersion: batch/v1
kind: Job
metadata:
  name: splatrig-merge
spec:
  backoffLimit: 2
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: registry.example.com/splatrig:0.1
          command: ["splatrig", "encode", "/data/frames", "-o", "/data/anim.mp4", "--fps", "30"]
          volumeMounts:
            - {name: data, mountPath: /data}
      volumes:
        - name: data
          persistentVolumeClaim: {claimName: splatrig-data}
