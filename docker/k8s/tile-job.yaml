# Batch tiles: an Indexed Job whose pod I renders tile I of 8 of the scene in the ConfigMap
# `tessera-scene` into the shared volume; then stitch-job.yaml puts them together.
#
#   kubectl create configmap tessera-scene --from-file=scene.json=scenes/soft-shadows.json
#   kubectl apply -f docker/k8s/tiles-volume.yaml -f docker/k8s/tile-job.yaml
#   kubectl wait --for=condition=complete job/tessera-tiles --timeout=1h
#   kubectl apply -f docker/k8s/stitch-job.yaml
#
# A tile is bit-identical wherever it is rendered, so a retried pod (backoffLimit) writes the
# same bytes; each tile carries a sidecar TILE.png.json that stitch checks.
apiVersion: batch/v1
kind: Job
metadata:
  name: tessera-tiles
spec:
  completionMode: Indexed
  completions: 8
  parallelism: 8
  backoffLimitPerIndex: 2
  maxFailedIndexes: 0
  template:
    spec:
      restartPolicy: Never
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001
      containers:
        - name: tile
          image: tessera:latest
          imagePullPolicy: IfNotPresent
          command:
            - bash
            - -c
            - >-
              exec tessera render /scene/scene.json --tiles 8 --index "$JOB_COMPLETION_INDEX"
              -o "/tiles/tile-$JOB_COMPLETION_INDEX.png"
          resources:
            requests: {cpu: "2", memory: 1Gi}
            limits: {cpu: "2", memory: 2Gi}
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities: {drop: [ALL]}
          volumeMounts:
            - {name: scene, mountPath: /scene, readOnly: true}
            - {name: tiles, mountPath: /tiles}
      volumes:
        - name: scene
          configMap: {name: tessera-scene}
        - name: tiles
          persistentVolumeClaim: {claimName: tessera-tiles}
