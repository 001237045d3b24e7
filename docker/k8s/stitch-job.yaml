# After tile-job.yaml completes: one pod stitches the 8 tiles into /tiles/image.png, refusing a
# missing, duplicated or foreign tile (exit code 2 with the reason in its log).
apiVersion: batch/v1
kind: Job
metadata:
  name: tessera-stitch
spec:
  backoffLimit: 0
  template:
    spec:
      restartPolicy: Never
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001
      containers:
        - name: stitch
          image: tessera:latest
          imagePullPolicy: IfNotPresent
          command:
            - bash
            - -c
            - exec tessera stitch /scene/scene.json -o /tiles/image.png /tiles/tile-*.png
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
