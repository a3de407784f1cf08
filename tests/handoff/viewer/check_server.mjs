// The view server's safety checks against a running `splatrig view`:
//   node check_server.mjs ORIGIN     (e.g. http://127.0.0.1:8765)
// Its own files are served; traversal, unknown paths, other methods, oversized or malformed
// requests get a 4xx (or the connection is refused cleanly) and the server keeps serving; 1,000
// requests from a loop all succeed. Prints one line per check; exit 1 on any failure.
import http from 'node:http';
import net from 'node:net';

const origin = new URL(process.argv[2]);
let failures = 0;
const check = (ok, what) => { console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}`); if (!ok) ++failures; };

// A raw request (the path is sent as written: no client-side normalisation); the status code or 0.
function raw(text, timeoutMs = 5000) {
  return new Promise((resolve) => {
    const s = net.connect(Number(origin.port), origin.hostname);
    let got = '';
    const done = () => { s.destroy(); const m = /^HTTP\/1\.[01] (\d{3})/.exec(got); resolve(m ? Number(m[1]) : 0); };
    s.setTimeout(timeoutMs, done);
    s.on('data', (d) => { got += d.toString('latin1'); if (got.includes('\r\n\r\n')) done(); });
    s.on('error', done);
    s.on('end', done);
    s.write(text);
  });
}
const get = (path) => raw(`GET ${path} HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n`);

check(await get('/') === 200, 'GET / is the page');
check(await get('/rig/view.json') === 200, 'GET /rig/view.json');
for (const p of ['/../../../../etc/passwd', '/rig/../../../../etc/passwd', '/%2e%2e/%2e%2e/etc/passwd',
                 '/..%2f..%2f..%2fetc%2fpasswd', '/vendor/../../rig/view.json', '//etc/passwd', '/nope.html',
                 '/rig/', '/index.html%00.js']) {
  const code = await get(p);
  check(code >= 400 && code < 500, `GET ${p} -> ${code} (4xx)`);
}
const post = await raw('POST / HTTP/1.1\r\nHost: x\r\nContent-Length: 5\r\nConnection: close\r\n\r\nhello');
check(post >= 400 && post < 500, `POST / -> ${post} (4xx)`);
const big = await raw(`POST /rig/view.json HTTP/1.1\r\nHost: x\r\nContent-Length: 1000000\r\nConnection: close\r\n\r\n` + 'x'.repeat(1000000));
check(big >= 400 && big < 500, `a 1 MB body -> ${big} (4xx)`);
const huge = await raw(`PUT /x HTTP/1.1\r\nHost: x\r\nContent-Length: 10000000000\r\nConnection: close\r\n\r\n`, 3000);
check(huge === 0 || (huge >= 400 && huge < 500), `a 10 GB Content-Length -> ${huge || 'closed'} (4xx or closed)`);
const longHeader = await raw(`GET / HTTP/1.1\r\nHost: x\r\nX-Big: ${'a'.repeat(200000)}\r\n\r\n`);
check(longHeader === 0 || (longHeader >= 400 && longHeader < 500), `a 200 KB header -> ${longHeader || 'closed'} (4xx or closed)`);
const junk = await raw('NONSENSE\r\n\r\n');
check(junk === 0 || (junk >= 400 && junk < 500), `a malformed request line -> ${junk || 'closed'} (4xx or closed)`);
check(await get('/') === 200, 'still serving after the bad requests');

// 1,000 requests from a loop over keep-alive connections.
const agent = new http.Agent({ keepAlive: true, maxSockets: 8 });
const one = (path) => new Promise((resolve) => {
  http.get({ host: origin.hostname, port: origin.port, path, agent }, (res) => {
    let n = 0;
    res.on('data', (d) => { n += d.length; });
    res.on('end', () => resolve({ code: res.statusCode, n }));
  }).on('error', (e) => resolve({ code: 0, error: e.message }));
});
const paths = ['/', '/rig/view.json', '/viewer.js', '/rig/skin.bin'];
let ok = 0;
const t0 = Date.now();
for (let i = 0; i < 1000; i += 8) {
  const batch = await Promise.all(paths.concat(paths).slice(0, Math.min(8, 1000 - i)).map(one));
  ok += batch.filter((r) => r.code === 200 && r.n > 0).length;
}
agent.destroy();
check(ok === 1000, `1,000 requests: ${ok} answered 200 (${Date.now() - t0} ms)`);
process.exit(failures ? 1 : 0);
