# One address for the replicas: http://tessera-server (port 80) inside the cluster. Only ready
# pods (those whose /readyz answers 200) are behind it. A client's requests stay on one pod
# (ClientIP affinity), so that its tiles find the scene it uploaded there; when that pod goes,
# the next answers 404 scene_not_found and the client uploads again. To spread one render over
# the pods, give the client each pod (or a headless Service's addresses) with --server.
apiVersion: v1
kind: Service
metadata:
  name: tessera-server
  labels: {app.kubernetes.io/name: tessera-server}
spec:
  selector: {app.kubernetes.io/name: tessera-server}
  sessionAffinity: ClientIP
  ports:
    - {name: http, port: 80, targetPort: http}
