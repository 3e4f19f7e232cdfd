// serve.mjs: a tiny static file server for the viewer (node's http module only, no dependencies).
//
//   node web/serve.mjs [--port 8080] [--host 127.0.0.1] [--mount /data=DIR]...
//
// Serves the repository (so the viewer finds web/, web/dist/ and node_modules/three/) on
// localhost, cross-origin isolated (COOP/COEP); / redirects to the viewer. --mount serves DIR under a URL prefix as well (the
// browser test serves its scratch files that way). --port 0 picks a free port. The first line on
// stdout is "serving http://HOST:PORT/", so a script can wait for it.
import http from 'node:http';
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');

const TYPES = {
  '.html': 'text/html; charset=utf-8', '.js': 'text/javascript; charset=utf-8', '.mjs': 'text/javascript; charset=utf-8',
  '.json': 'application/json', '.wasm': 'application/wasm', '.glb': 'model/gltf-binary', '.gltf': 'model/gltf+json',
  '.bin': 'application/octet-stream', '.css': 'text/css', '.png': 'image/png', '.jpg': 'image/jpeg', '.svg': 'image/svg+xml',
  '.md': 'text/plain; charset=utf-8',
};

function parseArgs(argv) {
  const options = { port: 8080, host: '127.0.0.1', mounts: [] };
  for (let i = 0; i < argv.length; ++i) {
    const arg = argv[i];
    const value = argv[i + 1];
    if (arg === '--port' && value !== undefined) options.port = Number(argv[++i]);
    else if (arg === '--host' && value !== undefined) options.host = argv[++i];
    else if (arg === '--mount' && value !== undefined && value.includes('=')) {
      const [prefix, dir] = argv[++i].split(/=(.*)/s);
      options.mounts.push({ prefix: '/' + prefix.replace(/^\/+|\/+$/g, '') + '/', dir: path.resolve(dir) });
    } else {
      console.error('usage: node web/serve.mjs [--port N] [--host H] [--mount /PREFIX=DIR]...');
      process.exit(2);
    }
  }
  if (!Number.isInteger(options.port) || options.port < 0 || options.port > 65535) {
    console.error(`serve.mjs: bad port ${options.port}`);
    process.exit(2);
  }
  return options;
}

// The file a URL path names, or null when it would leave its directory.
function resolve(urlPath, mounts) {
  let decoded;
  try {
    decoded = decodeURIComponent(urlPath);
  } catch {
    return null;
  }
  if (decoded.includes('\0')) return null;
  let base = root;
  let rest = decoded;
  for (const m of mounts) {
    if (decoded.startsWith(m.prefix)) {
      base = m.dir;
      rest = decoded.slice(m.prefix.length - 1);
      break;
    }
  }
  const file = path.resolve(base, '.' + path.posix.normalize('/' + rest));
  if (file !== base && !file.startsWith(base + path.sep)) return null;
  return file;
}

const options = parseArgs(process.argv.slice(2));
const server = http.createServer((req, res) => {
  const url = new URL(req.url, 'http://localhost');
  if (req.method !== 'GET' && req.method !== 'HEAD') {
    res.writeHead(405, { Allow: 'GET, HEAD' }).end();
    return;
  }
  if (url.pathname === '/') {
    res.writeHead(302, { Location: '/web/viewer/' + url.search }).end();
    return;
  }
  let file = resolve(url.pathname, options.mounts);
  if (!file) {
    res.writeHead(403).end('forbidden\n');
    return;
  }
  fs.stat(file, (err, st) => {
    if (!err && st.isDirectory()) {
      if (!url.pathname.endsWith('/')) {
        res.writeHead(301, { Location: url.pathname + '/' + url.search }).end();
        return;
      }
      file = path.join(file, 'index.html');
    }
    fs.stat(file, (err2, st2) => {
      if (err2 || !st2.isFile()) {
        res.writeHead(404, { 'Content-Type': 'text/plain' }).end(`not found: ${url.pathname}\n`);
        return;
      }
      res.writeHead(200, {
        'Content-Type': TYPES[path.extname(file).toLowerCase()] || 'application/octet-stream',
        'Content-Length': st2.size,
        'Cache-Control': 'no-store',
        // Cross-origin isolation (everything is same-origin here): pages may then measure their
        // memory (performance.measureUserAgentSpecificMemory, the browser test's streaming check).
        'Cross-Origin-Opener-Policy': 'same-origin',
        'Cross-Origin-Embedder-Policy': 'require-corp',
      });
      if (req.method === 'HEAD') {
        res.end();
        return;
      }
      fs.createReadStream(file).pipe(res);
    });
  });
});

server.listen(options.port, options.host, () => {
  const { address, port } = server.address();
  console.log(`serving http://${address}:${port}/`);
});
for (const signal of ['SIGINT', 'SIGTERM']) process.on(signal, () => server.close(() => process.exit(0)));
