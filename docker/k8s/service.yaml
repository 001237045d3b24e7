# One address for the replicas: http://tessera-server (port 80) inside the cluster. Only ready
# pods (those whose /readyz answers 200) are behind it.
apiVersion: v1
kind: Service
metadata:
  name: tessera-server
  labels: {app.kubernetes.io/name: tessera-server}
spec:
  selector: {app.kubernetes.io/name: tessera-server}
  ports:
    - {name: http, port: 80, targetPort: http}
