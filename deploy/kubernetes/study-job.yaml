# A 1000-trial `inspect study` (5 sizes x 100 seeds x 2 plans) as a Kubernetes Indexed Job: 10
# pods, pod I runs `--shard I/10` (JOB_COMPLETION_INDEX) into its own directory on a shared
# volume. A pod that is restarted resumes its shard (the trials already in its results.jsonl are
# skipped). When the Job has completed, apply the merge Job below.
#
#   docker build -t REGISTRY/inspect:latest . && docker push REGISTRY/inspect:latest
#   kubectl apply -f deploy/kubernetes/study-job.yaml           # the volume and the shards
#   kubectl wait --for=condition=complete --timeout=24h job/inspect-study
#   kubectl apply -f deploy/kubernetes/study-merge-job.yaml     # summary, figures
#
# Keep `completions`, `parallelism` and SHARDS equal, and every argument the same across the
# shards: `inspect merge` refuses shards of different arguments.
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: inspect-study-results
spec:
  accessModes: ["ReadWriteMany"]
  resources:
    requests:
      storage: 1Gi
---
apiVersion: batch/v1
kind: Job
metadata:
  name: inspect-study
  labels:
    app: inspect-study
    step: shards
spec:
  completionMode: Indexed
  completions: 10
  parallelism: 10
  # Retries per index (Kubernetes >= 1.29); a retried index resumes its shard.
  backoffLimitPerIndex: 3
  template:
    metadata:
      labels:
        app: inspect-study
    spec:
      restartPolicy: Never
      securityContext:
        # The image runs as uid 10001; let it write to the volume.
        fsGroup: 10001
      containers:
        - name: study
          image: REGISTRY/inspect:latest
          env:
            - name: SHARDS
              value: "10"
            # One rayon thread per requested core.
            - name: RAYON_NUM_THREADS
              value: "2"
          command: ["/bin/sh", "-c"]
          args:
            - >-
              exec inspect study --targets 10,20,30,40,50 --seeds 100 --plans mip,naive
              --shard "${JOB_COMPLETION_INDEX}/${SHARDS}"
              --out "/results/study/shard-${JOB_COMPLETION_INDEX}"
          resources:
            requests:
              cpu: "2"
              memory: 2Gi
            limits:
              memory: 4Gi
          volumeMounts:
            - name: results
              mountPath: /results
      volumes:
        - name: results
          persistentVolumeClaim:
            claimName: inspect-study-results
