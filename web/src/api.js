// The server's API: JSON requests, and jobs polled until they finish.

/** An error the server (or the network) reported, with a message fit to show. */
export class ApiError extends Error {}

/** A job that was cancelled before it finished: not an error to show. */
export class Cancelled extends Error {}

async function answer(response) {
  let body = null;
  try {
    body = await response.json();
  } catch {
    body = null;
  }
  if (!response.ok) {
    const message = body && body.error ? body.error : `${response.status} ${response.statusText}`;
    throw new ApiError(message);
  }
  return body;
}

/** GET or POST (JSON, FormData or nothing) a path of the API; throws ApiError with the server's message. */
export async function request(path, { json, form, post = false } = {}) {
  const options = post ? { method: "POST" } : {};
  if (json !== undefined) {
    options.method = "POST";
    options.headers = { "content-type": "application/json" };
    options.body = JSON.stringify(json);
  } else if (form !== undefined) {
    options.method = "POST";
    options.body = form;
  }
  let response;
  try {
    response = await fetch(path, options);
  } catch (error) {
    throw new ApiError(`the server did not answer (${error.message}); is csgpt serve still running?`);
  }
  return answer(response);
}

const sleep = (ms) => new Promise((resolve) => setTimeout(resolve, ms));

/**
 * Poll a job until it is done; calls onProgress(job) on every poll.
 * Resolves with the job's result; rejects with ApiError when the job failed, Cancelled when it was cancelled.
 */
export async function waitForJob(job, onProgress = () => {}) {
  let current = job;
  let delay = 150;
  for (;;) {
    onProgress(current);
    if (current.status === "done") return current.result;
    if (current.status === "failed") throw new ApiError(current.error || "the job failed");
    if (current.status === "cancelled") throw new Cancelled("cancelled");
    await sleep(delay);
    delay = Math.min(delay * 1.5, 1000);
    current = await request(`/api/jobs/${current.id}`);
  }
}

/** Ask the server to cancel a job (at once when it waits, at its next stage when it runs); resolves with the job. */
export function cancelJob(id) {
  return request(`/api/jobs/${id}/cancel`, { post: true });
}

/** Decode a base64 string of little-endian values into a typed array. */
export function decode(base64, Type) {
  const bytes = Uint8Array.from(atob(base64), (c) => c.charCodeAt(0));
  return new Type(bytes.buffer);
}
