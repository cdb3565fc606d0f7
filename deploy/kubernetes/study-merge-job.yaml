# The merge: summary.json, study.svg, timing.json, timing.svg and the combined results.jsonl in
# /results/study/merged, the same bytes (summary.json, study.svg) as one unsharded run.
apiVersion: batch/v1
kind: Job
metadata:
  name: inspect-study-merge
  labels:
    app: inspect-study
    step: merge
spec:
  backoffLimit: 1
  template:
    spec:
      restartPolicy: Never
      securityContext:
        fsGroup: 10001
      containers:
        - name: merge
          image: REGISTRY/inspect:latest
          command: ["/bin/sh", "-c"]
          args:
            - exec inspect merge /results/study/shard-* --out /results/study/merged
          volumeMounts:
            - name: results
              mountPath: /results
      volumes:
        - name: results
          persistentVolumeClaim:
            claimName: inspect-study-results
