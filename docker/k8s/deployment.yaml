# tessera-server replicas. Build the image (docker/Dockerfile), push it where the cluster pulls
# from, and set `image:` below; make the Secret of the bearer tokens (one a line,
# docs/http-api.md "Tokens"), then `kubectl apply -f docker/k8s/`:
#   openssl rand -hex 32 > tokens.txt
#   kubectl create secret generic tessera-tokens --from-file=tokens=tokens.txt
# A pod starts only once the Secret exists. After `kubectl create secret ... --dry-run=client
# -o yaml | kubectl apply -f -`, the file in the pods changes within a minute or so; a SIGHUP
# (or a rollout restart) makes the server read it.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: tessera-server
  labels: {app.kubernetes.io/name: tessera-server}
spec:
  replicas: 3
  selector:
    matchLabels: {app.kubernetes.io/name: tessera-server}
  strategy:
    type: RollingUpdate
    rollingUpdate: {maxUnavailable: 0, maxSurge: 1}
  template:
    metadata:
      labels: {app.kubernetes.io/name: tessera-server}
    spec:
      # Longer than the drain below: on SIGTERM /readyz turns 503 (the Service stops sending
      # work), the renders in flight finish, then the process exits 0.
      terminationGracePeriodSeconds: 60
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001  # the group of the tokens' Secret files (mode 0440)
        seccompProfile: {type: RuntimeDefault}
      containers:
        - name: tessera-server
          image: tessera:latest
          imagePullPolicy: IfNotPresent
          ports:
            - {name: http, containerPort: 8080}
          env:
            - {name: TESSERA_HOST, value: "0.0.0.0"}
            - {name: TESSERA_PORT, value: "8080"}
            # One render at a time on the pod's cores: tiles spread over pods, not queue in one.
            - {name: TESSERA_MAX_CONCURRENT, value: "1"}
            - {name: TESSERA_THREADS, value: "2"}
            - {name: TESSERA_DRAIN_TIMEOUT_S, value: "45"}
            # Built scenes kept for their next tiles: half the memory limit, the rest for the
            # render's image and a scene being uploaded.
            - {name: TESSERA_SCENE_CACHE_MB, value: "1024"}
            - {name: TESSERA_TOKEN_FILE, value: /run/secrets/tessera/tokens}
          resources:
            # Tracing is CPU-bound and holds the scene and one image; 1 GiB fits a 10 M-triangle
            # scene (about 60 bytes a triangle) and a 16 M-pixel float image; the limit leaves
            # room for the kept scenes (TESSERA_SCENE_CACHE_MB).
            requests: {cpu: "2", memory: 1Gi}
            limits: {cpu: "2", memory: 2Gi}
          readinessProbe:
            httpGet: {path: /readyz, port: http}
            periodSeconds: 5
            failureThreshold: 1
          livenessProbe:
            # /healthz answers while the process runs, even when every render slot is busy.
            httpGet: {path: /healthz, port: http}
            initialDelaySeconds: 5
            periodSeconds: 10
            failureThreshold: 3
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities: {drop: [ALL]}
          volumeMounts:
            - {name: tmp, mountPath: /tmp}
            - {name: tokens, mountPath: /run/secrets/tessera, readOnly: true}
      volumes:
        - {name: tmp, emptyDir: {}}
        # Not a subPath mount, so that an updated Secret reaches the pod.
        - name: tokens
          secret: {secretName: tessera-tokens, defaultMode: 0440}
